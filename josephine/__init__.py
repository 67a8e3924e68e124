"""josephine: weakly compressible SPH for water waves on coastal structures.

Implements the method of Cherfils, Pinon & Rivoalen (JNGCGC 2012), "Simulation en méthode
particulaire d'un écoulement de houle sur des ouvrages marins": eq. (4) of the paper with a
Gaussian kernel cut at 3 eps (eq. 2), a Rusanov density flux, ghost-particle slip walls, a
piston wavemaker, an absorbing zone and an immersed-boundary method.
"""

__version__ = "0.1.0"
