"""One temporary file rewritten with each input, for the readers under fuzz that take a path."""

from __future__ import annotations

import tempfile
from pathlib import Path


class FileInput:
    def __init__(self, name: str) -> None:
        self._folder = tempfile.TemporaryDirectory(prefix="pose2drone-fuzz-")
        self.folder = Path(self._folder.name)
        self.path = self.folder / name

    def write(self, data: bytes) -> Path:
        self.path.write_bytes(data)
        return self.path
