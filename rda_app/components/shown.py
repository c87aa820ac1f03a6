"""Showing some of a layout's items with one change of the page.

BokehJS lays out again the whole root a model belongs to, every figure of the page included,
for each change of a layout property, and ``visible`` is one: hiding three set-point fields
one by one lays the Simulate page out three times (85-115 ms each with the paper example's
figures, headless Chromium on this project's 2-core machine, 2026-12-24).  A change of a
layout's children is laid out once.
"""


def show_only(layout, items, shown):
    """Lay out in ``layout`` the ``items`` whose ``shown`` flag is true, in their order.

    Each item's ``visible`` follows its flag (the app and its tests read it), but the page gets
    one change, of ``layout``'s children: an item is made visible before it joins the layout
    and hidden after it has left it, when no model of it is on the page.

    Parameters
    ----------
    layout : panel.layout.ListLike
        A Row, Column or FlexBox holding nothing but (some of) ``items``.
    items : sequence of panel.viewable.Viewable
    shown : sequence of bool
        One flag per item.
    """
    items, shown = list(items), [bool(s) for s in shown]
    if len(items) != len(shown):
        raise ValueError(f"shown: one flag per item is needed ({len(items)} items, {len(shown)} flags)")
    for item, on in zip(items, shown):
        if on:
            item.visible = True
    layout.objects = [item for item, on in zip(items, shown) if on]
    for item, on in zip(items, shown):
        if not on:
            item.visible = False
