"""The one error the cell package raises for bad input."""

from __future__ import annotations


class CellError(Exception):
    """A cell file (or something it points at) is unusable.

    The message is one line naming the file and the key path, e.g.
    ``cell.yaml: robots.robot1.targets.home: 5 values, robot has 6 joints``.
    """

    def __init__(self, file: str, key: str, problem: str) -> None:
        self.file = file
        self.key = key
        self.problem = problem
        where = f"{file}: {key}" if key else file
        super().__init__(f"{where}: {problem}")
