"""Whether a panel's texts fit the sidebar: the layout tree that Blender's UILayout.introspect()
returns (containers with their buttons' draw strings), measured with the UI font.

A column gives each child its whole width; a row gives its children equal shares (as the
aligned rows of short buttons in our panels are drawn). A button's text is cut when it is wider
than its share less Blender's clip margin (a quarter widget unit on each side); checkboxes,
menus, search fields and number fields draw a box, an arrow or their value beside the text and
need one widget unit more; a button without text (an icon) needs one unit.

The layout width of a panel is the region's width less the tab strip and the panel's margins:
55 px at UI scale 1, measured on docs/images/ui_generate.png (buttons 174 px wide in Blender
3.4's 229 px default sidebar). Lengths are pixels at UI scale 1, multiplied by the scale."""

UNIT = 20.0
CLIP_MARGINS = 2 * 0.25 * UNIT
PANEL_MARGINS = 55.0
#: Blender's button types (eButType, n << 9) with a box, an arrow or a value beside their text:
#: menu, button menu, number, number slider, checkbox (and its inverse), search menu.
EXTRA_UNIT_TYPES = {4 << 9, 5 << 9, 6 << 9, 7 << 9, 13 << 9, 14 << 9, 41 << 9}
#: Separators and spacers: no width of their own.
SEPARATOR_TYPES = {54 << 9, 55 << 9, 56 << 9}


def layout_width(region_width, scale=1.0):
    return region_width - PANEL_MARGINS * scale


def is_container(item):
    kind = item.get("type")
    return isinstance(kind, str) and kind.startswith("LAYOUT")


def is_row(item):
    return item.get("type") in ("LAYOUT_ROW", "LAYOUT_SPLIT")


def need(item, text_width, scale=1.0):
    """Width an introspected item needs: a row, its widest child times the children; a column,
    its widest child; a button, its text, margins and extras."""
    if is_container(item):
        children = [need(c, text_width, scale) for c in item.get("items", [])]
        if not children:
            return 0.0
        return max(children) * len(children) if is_row(item) else max(children)
    kind = item.get("type")
    if kind in SEPARATOR_TYPES:
        return 0.0
    text = item.get("draw_string", "")
    if not text:
        return UNIT * scale
    return text_width(text) + (CLIP_MARGINS + (UNIT if kind in EXTRA_UNIT_TYPES else 0.0)) * scale


def cut_texts(item, width, text_width, scale=1.0):
    """[(texts, needed, width)] for every button whose text is cut in width (what item has)."""
    if not is_container(item):
        needed = need(item, text_width, scale)
        return [([item["draw_string"]], round(needed, 1), round(width, 1))] if needed > width and item.get("draw_string") else []
    children = item.get("items", [])
    share = width / len(children) if is_row(item) and children else width
    return [cut for c in children for cut in cut_texts(c, share, text_width, scale)]
