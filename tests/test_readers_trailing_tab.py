"""A tab-separated file whose last line ends in a tab has an empty last field: read in pieces
it is the same as read whole (the piecewise reader took the trailing tab for blank space and
saw one field fewer; found by CI's random draw of the out-of-core property)."""

import numpy as np
import pytest

from orthodiff.io import open_table, read_table


@pytest.mark.parametrize("engine", ["pyarrow", "numpy"])
@pytest.mark.parametrize("text", ["0.125\t", "0.125\t\n", "1.5\t2.5\n0.125\t", "0.125\t \n\n"])
def test_a_trailing_tab_is_an_empty_last_field_whole_and_in_pieces(tmp_path, engine, text):
    path = tmp_path / "s.tsv"
    path.write_bytes(text.encode())
    whole = read_table(path, missing="nan").data
    assert whole.shape[1] == 2 and np.isnan(whole[-1, 1]) and whole[-1, 0] == 0.125
    for rows in (1, 2, 50):
        part = np.concatenate(list(open_table(path, missing="nan", engine=engine).chunks(rows)))
        np.testing.assert_array_equal(part, whole)
    with pytest.raises(ValueError) as a:
        read_table(path, missing="raise")
    with pytest.raises(ValueError) as b:
        np.concatenate(list(open_table(path, missing="raise", engine=engine).chunks(1)))
    assert str(a.value) == str(b.value)
    assert "is blank (a missing value)" in str(a.value)
