"""JSON messages into numpy columns: the dtype and shape of every kind of field."""

import numpy as np

from rcm_hil.recording.columns import column, columns


def test_floats_with_nulls_become_float64_with_nan():
    out = column([0.5, None, 2])
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, [0.5, np.nan, 2.0])


def test_integers_stay_integers_and_ids_past_int64_become_uint64():
    assert column([0, 1, 2]).dtype == np.int64
    big = column([12761950183147485884, 1])
    assert big.dtype == np.uint64 and int(big[0]) == 12761950183147485884


def test_booleans_are_bool_unless_one_is_null():
    assert column([True, False]).dtype == bool
    assert column([True, None]).dtype == object


def test_vectors_are_rows_and_a_null_vector_is_a_row_of_nan():
    out = column([[1.0, 2.0, 3.0], None, [4.0, 5.0, 6.0]])
    assert out.shape == (3, 3)
    np.testing.assert_array_equal(out[1], [np.nan] * 3)
    np.testing.assert_array_equal(out[2], [4.0, 5.0, 6.0])


def test_nested_arrays_keep_their_shape():
    assert column([[[1.0, 2.0], [3.0, 4.0]]] * 4).shape == (4, 2, 2)


def test_ragged_arrays_and_objects_stay_objects():
    ragged = column([[1.0, 2.0], [1.0]])
    assert ragged.dtype == object and ragged[1] == [1.0]
    objects = column([{"code": 1}, None])
    assert objects.dtype == object and objects[0] == {"code": 1} and objects[1] is None


def test_a_field_null_throughout_is_all_nan():
    out = column([None, None])
    assert out.shape == (2,) and np.isnan(out).all()


def test_strings_become_numpy_strings():
    out = column(["8205", "00"])
    assert out.dtype.kind == "U" and list(out) == ["8205", "00"]


def test_columns_take_every_field_and_fill_the_missing_with_null():
    table = columns([{"seq": 0, "a": 1.5}, {"seq": 1, "b": "x"}, 7])
    assert list(table) == ["seq", "a", "b", "value"]
    np.testing.assert_array_equal(table["a"], [1.5, np.nan, np.nan])
    np.testing.assert_array_equal(table["value"], [np.nan, np.nan, 7.0])
