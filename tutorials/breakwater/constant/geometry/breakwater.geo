// A trapezoidal submerged breakwater, 0.6 m at its base, 0.2 m at its crest, 0.15 m high, its
// base on y = 0 from x = 0 to 0.6 m. breakwater.msh was made from this file with
//   gmsh -2 -format msh41 breakwater.geo -o breakwater.msh
// (gmsh 4.15, its Python wheel): its triangles' outline is the trapezoid, each side cut into
// several mesh edges.
lc = 0.05;
Point(1) = {0.0, 0.0, 0, lc};
Point(2) = {0.6, 0.0, 0, lc};
Point(3) = {0.4, 0.15, 0, lc};
Point(4) = {0.2, 0.15, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Physical Curve("outline") = {1, 2, 3, 4};
Physical Surface("breakwater") = {1};
