"""Tables that fit the terminal and never cut a value (the sweep's and the benchmarks' tables).

A table is a list of columns of text cells. *Key* columns say which row it is (scenario,
planner, a swept value): a key that is the same on every row goes to the title instead, and the
other keys are repeated in every part. The value columns are packed into as few parts as the
width allows: a header wraps between its words, a cell never wraps and is never cut (no
ellipsis), so ``adaptive-1`` and ``adaptive-2`` stay apart at any width; a part whose keys alone
are wider than the terminal is printed whole, for the terminal to wrap. ``NA`` marks a statistic
that is undefined (a 95 % CI of one run).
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


def _need(col: Column) -> int:
    """The least width of a column: its longest value, or the longest word of its header."""
    return max(col.width, *(len(w) for w in col.header.split()), 1)


def _natural(col: Column) -> int:
    """Its width with the header on one line."""
    return max(col.width, len(col.header), 1)


def _frame(n: int) -> int:
    """Width of a table's frame for n columns: a space each side of every cell and n + 1 rules."""
    return 3 * n + 1


def _widths(columns: list[Column], width: int) -> list[int]:
    """Each column's width: its natural one if all fit in ``width``, else its least plus what is
    left, given in column order (a header then wraps between its words)."""
    natural = [_natural(c) for c in columns]
    if sum(natural) + _frame(len(columns)) <= width:
        return natural
    out = [_need(c) for c in columns]
    spare = width - _frame(len(columns)) - sum(out)
    for i, nat in enumerate(natural):
        extra = max(0, min(nat - out[i], spare))
        out[i] += extra
        spare -= extra
    return out


def _table(title: str, columns: list[Column], caption: str | None, width: int):
    from rich.table import Table
    from rich.text import Text  # plain text: a value such as "[1, 2]" is not read as markup

    t = Table(title=Text(title), title_justify="left", caption=Text(caption) if caption else None,
              caption_justify="left")
    for col, w in zip(columns, _widths(columns, width)):
        t.add_column(Text(col.header), justify=col.justify, width=w, overflow="fold")
    n = max((len(c.cells) for c in columns), default=0)
    for i in range(n):
        t.add_row(*[Text(c.cells[i] if i < len(c.cells) else "") for c in columns])
    return t


def fit(title: str, columns: list[Column], console, caption: str | None = None) -> list:
    """The rich tables (one, or parts) that show ``columns`` within ``console.width``."""
    width = console.width
    rows = max((len(c.cells) for c in columns), default=0)
    constant = [c for c in columns if c.key and rows > 1 and len(set(c.cells)) == 1]
    if constant:
        title += " (" + ", ".join(f"{c.header} {c.cells[0]}" for c in constant) + ")"
    keys = [c for c in columns if c.key and c not in constant]
    values = [c for c in columns if not c.key]
    if not values:
        return [_table(title, keys, caption, width)]

    def fits(part: list[Column]) -> bool:
        cols = keys + part
        return sum(_need(c) for c in cols) + _frame(len(cols)) <= width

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
        out.append(_table(head, keys + part, caption if i == len(parts) - 1 else None, width))
    return out


def print_fitted(console, title: str, columns: list[Column], caption: str | None = None) -> None:
    """Print ``fit(...)``, parts one under the other. A part wider than the console (its keys
    alone do not fit) is printed whole, not cropped: the terminal wraps its lines."""
    width = console.width
    for table in fit(title, columns, console, caption):
        need = sum(c.width for c in table.columns) + _frame(len(table.columns))
        console.width = max(width, need)  # (print's own width= cannot exceed the console's)
        try:
            console.print(table, crop=False)
        finally:
            console.width = width
