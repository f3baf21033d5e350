"""Atheris: any bytes as the face-template file give Templates or a TemplateError, nothing else."""

from __future__ import annotations

import sys

import atheris
import numpy  # noqa: F401  (imported uninstrumented: only our parser is worth the coverage)

from file_input import FileInput

with atheris.instrument_imports(include=["pose2drone.perception.identity"]):
    from pose2drone.perception.identity.templates import TemplateError, load_templates

FILE = FileInput("users.json")


def TestOneInput(data: bytes) -> None:
    try:
        load_templates(FILE.write(data))
    except TemplateError:
        pass


if __name__ == "__main__":
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()
