"""Unit tests for josephine.io.fields: field files in ascii and binary, and their errors."""

from __future__ import annotations

import time

import numpy as np
import pytest

from josephine.case.dictionary import DictionaryError, parse_string
from josephine.errors import JosephineError
from josephine.io.fields import read_field, write_field

ARCH = '"LSB;label=64;scalar=64"'


def header(cls: str, fmt: str = "binary", arch: str | None = ARCH) -> bytes:
    arch_line = f"    arch        {arch};\n" if arch is not None else ""
    return (
        "/*--------------------------------*- C++ -*----------------------------------*\\\n"
        "\\*---------------------------------------------------------------------------*/\n"
        "FoamFile\n{\n"
        f"    version     2.0;\n    format      {fmt};\n{arch_line}"
        f'    class       {cls};\n    location    "0";\n    object      f;\n}}\n'
        "// * * * //\n\n"
    ).encode()


def read_error(path) -> JosephineError:
    with pytest.raises(JosephineError) as info:
        read_field(path)
    assert info.value.file == str(path)
    return info.value


ARRAYS = {
    "scalarField": np.array([0.0, -1.5, 1e-300, 3.0e12, np.pi]),
    "vectorField": np.array([[0.0, 1.0, 2.0], [-1e-7, 0.5, np.e], [3.0, 4.0, 5.0]]),
    "labelField": np.array([0, -1, 7, 2**62, -(2**63)], dtype=np.int64),
}


@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
@pytest.mark.parametrize("cls", list(ARRAYS))
def test_round_trip(tmp_path, cls, binary):
    path = tmp_path / "0.5" / "f"
    write_field(path, ARRAYS[cls], object_name="f", location="0.5", binary=binary)
    back = read_field(path)
    expected_dtype = np.int64 if cls == "labelField" else np.float64
    assert back.dtype == expected_dtype
    assert back.shape == ARRAYS[cls].shape
    np.testing.assert_array_equal(back, ARRAYS[cls])
    assert back.flags.writeable


@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
@pytest.mark.parametrize("shape", [(0,), (0, 3)])
def test_empty_fields(tmp_path, shape, binary):
    path = tmp_path / "f"
    write_field(path, np.zeros(shape), object_name="f", location="0", binary=binary)
    assert read_field(path).shape == shape


@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
def test_non_finite_values_round_trip(tmp_path, binary):
    values = np.array([np.nan, np.inf, -np.inf, 1.0])
    write_field(tmp_path / "f", values, object_name="f", location="0", binary=binary)
    np.testing.assert_array_equal(read_field(tmp_path / "f"), values)


def test_header_contents(tmp_path):
    path = tmp_path / "U"
    write_field(path, np.zeros((2, 3)), object_name="U", location="0.5", binary=True)
    data = path.read_bytes()
    text = data[: data.index(b"}") + 1].decode()
    h = parse_string(text)["FoamFile"]
    assert h["format"] == "binary"
    assert h["class"] == "vectorField"
    assert h["arch"] == "LSB;label=64;scalar=64"
    assert h["location"] == "0.5"
    assert h["object"] == "U"
    assert b"\n2\n(" in data


def test_ascii_layout(tmp_path):
    path = tmp_path / "U"
    write_field(path, np.array([[1.0, 2.0, 3.0]]), object_name="U", location="0", binary=False)
    assert b"\n1\n(\n(1.0 2.0 3.0)\n)\n" in path.read_bytes()


def test_2d_vectors_are_written_with_zero_z(tmp_path):
    write_field(tmp_path / "U", np.array([[1.0, 2.0]]), object_name="U", location="0")
    np.testing.assert_array_equal(read_field(tmp_path / "U"), [[1.0, 2.0, 0.0]])


def test_other_dtypes_are_converted(tmp_path):
    write_field(tmp_path / "a", np.arange(3, dtype=np.int32), object_name="a", location="0")
    assert read_field(tmp_path / "a").dtype == np.int64
    write_field(tmp_path / "b", np.ones(3, dtype=np.float32), object_name="b", location="0")
    assert read_field(tmp_path / "b").dtype == np.float64


@pytest.mark.parametrize(
    "array", [np.zeros((2, 4)), np.zeros((2, 2, 3)), np.array(["a"]), np.zeros((2, 3), dtype=int)]
)
def test_unsupported_arrays_are_rejected(tmp_path, array):
    with pytest.raises(ValueError, match="a field must be"):
        write_field(tmp_path / "f", array, object_name="f", location="0")
    assert not (tmp_path / "f").exists()


def test_write_is_atomic_no_temporary_left(tmp_path):
    write_field(tmp_path / "f", np.zeros(4), object_name="f", location="0")
    assert [p.name for p in tmp_path.iterdir()] == ["f"]


@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
def test_large_field_speed_sanity(tmp_path, binary):
    values = np.random.default_rng(1).random((100_000, 3))
    path = tmp_path / "U"
    start = time.perf_counter()
    write_field(path, values, object_name="U", location="0", binary=binary)
    back = read_field(path)
    elapsed = time.perf_counter() - start
    np.testing.assert_array_equal(back, values)
    print(f"100k vectors {'binary' if binary else 'ascii'}: write+read {elapsed:.3f} s")


def test_reads_openfoam_style_files_with_comments(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(
        header("scalarField", "ascii") + b"// a comment\n3\n(\n1\n2.5\n-3\n)\n\n// end\n"
    )
    np.testing.assert_array_equal(read_field(path), [1.0, 2.5, -3.0])


def test_reads_label_32_binary(tmp_path):
    path = tmp_path / "ids"
    data = np.array([1, -2, 3], dtype="<i4").tobytes()
    path.write_bytes(
        header("labelField", arch='"LSB;label=32;scalar=64"') + b"3\n(" + data + b")\n"
    )
    back = read_field(path)
    assert back.dtype == np.int64
    np.testing.assert_array_equal(back, [1, -2, 3])


def test_binary_without_arch_assumes_lsb_64(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", arch=None) + b"2\n(" + np.ones(2).tobytes() + b")")
    np.testing.assert_array_equal(read_field(path), [1.0, 1.0])


# -- errors: one test per message ------------------------------------------------------------


def test_missing_file(tmp_path):
    e = read_error(tmp_path / "nothere")
    assert isinstance(e, DictionaryError)
    assert e.message == "cannot read file: no such file"


def test_truncated_binary(tmp_path):
    path = tmp_path / "p"
    write_field(path, np.zeros(1000), object_name="p", location="0")
    data = path.read_bytes()
    path.write_bytes(data[: data.index(b"\n1000\n(") + 7 + 998 * 8 + 3])
    e = read_error(path)
    assert e.message == "expected 1000 values, file holds 998 (the file is truncated)"


def test_truncated_ascii_scalars(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", "ascii") + b"1000\n(\n" + b"1\n" * 998)
    e = read_error(path)
    assert (
        e.message == "expected 1000 values, file holds 998 (no closing ')': the file is truncated)"
    )


def test_truncated_ascii_vectors(tmp_path):
    path = tmp_path / "U"
    path.write_bytes(header("vectorField", "ascii") + b"5\n(\n" + b"(1 2 3)\n" * 4)
    e = read_error(path)
    assert e.message == "expected 5 values, file holds 4 (no closing ')': the file is truncated)"


def test_truncated_ascii_vectors_mid_value(tmp_path):
    path = tmp_path / "U"
    path.write_bytes(header("vectorField", "ascii") + b"5\n(\n" + b"(1 2 3)\n" * 3 + b"(1 2")
    e = read_error(path)
    assert e.message == "expected 5 values, file holds 3 (no closing ')': the file is truncated)"


def test_ascii_count_mismatch(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", "ascii") + b"3\n(\n1\n2\n3\n4\n)\n")
    assert read_error(path).message == "expected 3 values, file holds 4"


def test_ascii_bad_number(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", "ascii") + b"3\n(\n1\nabc\n3\n)\n")
    assert read_error(path).message == "'abc' in the list is not a number"


def test_ascii_bad_label(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("labelField", "ascii") + b"2\n(\n1\n2.5\n)\n")
    assert read_error(path).message == "'2.5' in the list is not a 64-bit integer"


def test_ascii_label_overflow(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("labelField", "ascii") + b"1\n(\n99999999999999999999\n)\n")
    assert read_error(path).message == "'99999999999999999999' in the list is not a 64-bit integer"


def test_malformed_vector_list(tmp_path):
    path = tmp_path / "U"
    path.write_bytes(header("vectorField", "ascii") + b"2\n(\n(1 2 3)\n(4 5)\n)\n")
    assert read_error(path).message == (
        "malformed vector list: every value must be written (x y z)"
    )


def test_parentheses_in_scalar_list(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", "ascii") + b"1\n(\n(1 2 3)\n)\n")
    assert read_error(path).message == (
        "malformed list: a scalar or label field holds plain numbers"
    )


def test_binary_missing_closing_parenthesis(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField") + b"2\n(" + np.ones(3).tobytes() + b")")
    assert read_error(path).message.startswith("expected ')' after the 2 values, found ")


def test_no_header(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(b"// nothing\n3\n(1 2 3)\n")
    e = read_error(path)
    assert isinstance(e, DictionaryError)
    assert e.message == ("expected the 'FoamFile' header at the start of a field file, found '3'")
    assert e.line == 2


def test_header_without_brace(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(b"FoamFile version 2.0;\n")
    assert read_error(path).message == "expected '{' after 'FoamFile'"


def test_unclosed_header(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(b"FoamFile\n{\n    version 2.0;\n")
    e = read_error(path)
    assert e.message == "unclosed '{' opened at line 2: the FoamFile header never ends"


def test_bad_header_syntax(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(b"FoamFile\n{\n    version 2.0\n    format ascii;\n}\n")
    e = read_error(path)
    assert isinstance(e, DictionaryError)
    assert e.message == "missing ';' after 'version 2.0'?"
    assert e.line == 3


def test_unknown_class(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("volScalarField", "ascii") + b"1\n(\n1\n)\n")
    e = read_error(path)
    assert e.message == (
        "unknown field class 'volScalarField'; expected one of scalarField, vectorField, labelField"
    )
    assert e.line == 8


def test_unknown_format(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", "hdf5") + b"1\n(\n1\n)\n")
    assert read_error(path).message == (
        "unknown format 'hdf5' in the FoamFile header; expected ascii or binary"
    )


def test_header_without_class(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(b"FoamFile { version 2.0; format ascii; }\n1\n(\n1\n)\n")
    assert read_error(path).message == "the FoamFile header has no 'class' entry"


def test_big_endian_arch(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", arch='"MSB;label=64;scalar=64"') + b"0\n()")
    assert read_error(path).message.startswith("binary field written on a big-endian machine")


def test_single_precision_arch(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", arch='"LSB;label=32;scalar=32"') + b"0\n()")
    assert read_error(path).message == (
        'unsupported scalar size in arch "LSB;label=32;scalar=32"; expected scalar=64'
    )


def test_unsupported_label_size(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("labelField", arch='"LSB;label=16;scalar=64"') + b"0\n()")
    assert read_error(path).message.startswith("unsupported label size in arch")


def test_missing_size(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", "ascii") + b"(\n1\n)\n")
    assert read_error(path).message.startswith(
        "expected the number of values after the FoamFile header, found "
    )


def test_missing_opening_parenthesis(tmp_path):
    path = tmp_path / "p"
    path.write_bytes(header("scalarField", "ascii") + b"2\n1 2\n")
    assert read_error(path).message.startswith("expected '(' after the size 2, found ")
