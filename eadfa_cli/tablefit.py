"""Tables that fit the terminal and never cut a value (the sweep's and the benchmarks' tables).

A table is a list of columns of text cells. *Key* columns say which row it is (scenario,
planner, a swept value): a key that is the same on every row goes to the title instead, and the
other keys are repeated in every part. The value columns are packed into as few parts as the
width allows: a header wraps between its words, a cell never wraps and is never cut (no
ellipsis), so ``adaptive-1`` and ``adaptive-2`` stay apart at any width. ``NA`` marks a
statistic that is undefined (a 95 % CI of one run).
"""

from __future__ import annotations

from dataclasses import dataclass

NA = "n/a"


@dataclass
class Column:
    header: str
    cells: list[str]
    key: bool = False  # identifies the row: repeated in every part, never wrapped
    justify: str = "right"

    @property
    def width(self) -> int:
        return max((len(c) for c in self.cells), default=1)


def _table(title: str, columns: list[Column], caption: str | None):
    from rich.table import Table
    from rich.text import Text  # plain text: a value such as "[1, 2]" is not read as markup

    t = Table(title=Text(title), title_justify="left", caption=Text(caption) if caption else None,
              caption_justify="left")
    for col in columns:
        # no column is narrower than its longest value or the longest word of its header: the
        # header wraps between its words, a value never
        t.add_column(Text(col.header), justify=col.justify, no_wrap=False, overflow="fold",
                     min_width=max(col.width, *(len(w) for w in col.header.split()), 1))
    n = max((len(c.cells) for c in columns), default=0)
    for i in range(n):
        t.add_row(*[Text(c.cells[i] if i < len(c.cells) else "") for c in columns])
    return t


def _min_width(console, table) -> int:
    """The least width ``table`` renders in without wrapping a cell (not capped at the console's)."""
    return table.__rich_measure__(console, console.options.update_width(1 << 16)).minimum


def fit(title: str, columns: list[Column], console, caption: str | None = None) -> list:
    """The rich tables (one, or parts) that show ``columns`` within ``console.width``."""
    rows = max((len(c.cells) for c in columns), default=0)
    constant = [c for c in columns if c.key and rows > 1 and len(set(c.cells)) == 1]
    if constant:
        title += " (" + ", ".join(f"{c.header} {c.cells[0]}" for c in constant) + ")"
    keys = [c for c in columns if c.key and c not in constant]
    values = [c for c in columns if not c.key]
    if not values:
        return [_table(title, keys, caption)]
    def fits(part: list[Column]) -> bool:
        return _min_width(console, _table(title, keys + part, None)) <= console.width

    parts: list[list[Column]] = [[]]  # greedily: the fewest parts, in column order
    for col in values:
        if parts[-1] and not fits(parts[-1] + [col]):
            parts.append([col])
        else:
            parts[-1].append(col)
    if len(parts) > 1:  # as many columns in each part as they can take, not a crowded first part
        per = -(-len(values) // len(parts))
        even = [values[i:i + per] for i in range(0, len(values), per)]
        if len(even) == len(parts) and all(fits(p) for p in even):
            parts = even
    out = []
    for i, part in enumerate(parts):
        head = title if len(parts) == 1 else f"{title} [{i + 1}/{len(parts)}]"
        out.append(_table(head, keys + part, caption if i == len(parts) - 1 else None))
    return out


def print_fitted(console, title: str, columns: list[Column], caption: str | None = None) -> None:
    """Print ``fit(...)``, parts one under the other. A part wider than the console (its keys
    alone do not fit) is printed whole, not cropped: the terminal wraps its lines."""
    for table in fit(title, columns, console, caption):
        console.print(table, crop=False)
