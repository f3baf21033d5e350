"""Atheris: any bytes as a --config TOML file give a Config or a ConfigError, nothing else."""

from __future__ import annotations

import sys

import atheris

from file_input import FileInput

with atheris.instrument_imports(include=["pose2drone.config", "tomllib"]):
    from pose2drone.config import ConfigError, load_config

FILE = FileInput("config.toml")


def TestOneInput(data: bytes) -> None:
    try:
        load_config(FILE.write(data))
    except ConfigError:
        pass


if __name__ == "__main__":
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()
