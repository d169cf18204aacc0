"""Where a key is written in a study file: its line, for the messages that name a mistake.

tomllib gives no positions, so the line is found by scanning the file's text: the table headers
(`[a.b]`) are followed line by line, and the key's line is the first line `key =` (bare or
quoted) under its table's header; a missing key points at its table's header.
"""

import re

_HEADER = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"""^\s*("([^"]*)"|'([^']*)'|[A-Za-z0-9_-]+)\s*=""")


def locate(text, table, key=None):
    """The 1-based line of `key` under the header of `table` (a dotted name, "" for the top
    level), or of the header itself when key is None or not written; None if neither is found."""
    current, header_line, found = "", None, None
    for number, line in enumerate(text.splitlines(), start=1):
        header = _HEADER.match(line)
        if header:
            current = ".".join(part.strip().strip('"').strip("'")
                               for part in header.group(1).split("."))
            if current == table and header_line is None:
                header_line = number
            continue
        if current != table or key is None:
            continue
        match = _KEY.match(line)
        if match:
            name = match.group(2) if match.group(2) is not None else (
                match.group(3) if match.group(3) is not None else match.group(1))
            if name == key:
                found = number
                break
    return found if found is not None else header_line
