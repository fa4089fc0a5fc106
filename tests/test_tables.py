import pytest

from lynxlab.tables import table


def test_renders_markdown_and_html_with_formatting():
    t = table(["a", "b"], [("x", 1.23456), ("y<", float("nan"))], title="T", fmt="{:.2f}")
    md = t.to_markdown()
    assert "| a | b |" in md and "| x | 1.23 |" in md and "NaN" in md
    assert "<caption>T</caption>" in t._repr_html_() and "y&lt;" in t._repr_html_()


def test_row_length_is_checked():
    with pytest.raises(ValueError, match="rows\\[0\\]"):
        table(["a", "b"], [(1,)])
