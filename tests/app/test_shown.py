"""rda_app.components.shown.show_only: the items' ``visible`` follows, and no item changes ``visible`` on the page.

An item is hidden only once it has left the layout (no model of it is left for the change to reach), and
shown before it joins it (its new model is made visible), so the page gets one change: the layout's children.
"""

import panel as pn
import pytest
from bokeh.document import Document

from rda_app.components.shown import show_only


def _drawn(layout):
    """``layout``'s root model in a new document."""
    doc = Document()
    root = layout.get_root(doc)
    doc.add_root(root)
    return root


def _models(item):
    return list({id(m): m for m, _ in item._models.values()}.values())


def test_hidden_items_leave_the_page_before_they_are_hidden_and_shown_ones_join_it_visible():
    items = [pn.widgets.FloatInput(name=n, value=1.0) for n in "xyz"]
    row = pn.Row(*items)
    root = _drawn(row)
    (x_model,), shown_model = _models(items[0]), _models(items[1])[0]
    show_only(row, items, [False, True, False])
    assert [w.visible for w in items] == [False, True, False]
    assert row.objects == [items[1]] and root.children == [shown_model]
    assert _models(items[0]) == [] and _models(items[2]) == []      # nothing of theirs on the page
    assert x_model.visible                                          # it left before it was hidden
    show_only(row, items, [True, True, True])
    assert all(w.visible for w in items) and row.objects == items
    assert len(root.children) == 3 and all(m.visible for m in root.children)
    assert root.children[1] is shown_model                          # an item that stays keeps its model


def test_unchanged_flags_leave_the_layout_as_it_is():
    items = [pn.widgets.FloatInput(name=n) for n in "ab"]
    column = pn.Column(*items)
    root = _drawn(column)
    before = list(root.children)
    show_only(column, items, [True, True])
    assert root.children == before


def test_one_flag_per_item_is_needed():
    with pytest.raises(ValueError, match="one flag per item"):
        show_only(pn.Row(), [pn.widgets.FloatInput()], [True, False])
