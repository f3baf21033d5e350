"""Decodes the protobuf messages of an MCAP channel from the schema the file itself carries (a
FileDescriptorSet, as the Foxglove SDK writes its well-known schemas): no generated code needed."""

from __future__ import annotations

from collections.abc import Callable

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.message import Message


def decoder(schema_name: str, schema_data: bytes) -> Callable[[bytes], Message]:
    """bytes -> message for the schema named `schema_name`; ValueError where the schema is unusable."""
    try:
        files = descriptor_pb2.FileDescriptorSet.FromString(schema_data)
        pool = descriptor_pool.DescriptorPool()
        for file in files.file:
            pool.Add(file)
        cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))
    except Exception as exc:  # noqa: BLE001 - protobuf raises its own kinds for a bad descriptor
        raise ValueError(f"cannot decode schema {schema_name}: {exc}") from None
    return cls.FromString
