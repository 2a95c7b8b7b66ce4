"""Decoding of the scene's Foxglove messages (protobuf, described by the schema they were recorded or served
with), for checks and pictures of what a viewer receives. Imports no rclpy."""
from __future__ import annotations

from functools import cache

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory


@cache
def message_class(schema_name: str, schema_data: bytes):
    """The protobuf class of ``schema_name`` from its schema (a serialized FileDescriptorSet)."""
    files = descriptor_pb2.FileDescriptorSet.FromString(schema_data)
    pool = descriptor_pool.DescriptorPool()
    for f in files.file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))


def decode(schema_name: str, schema_data: bytes, data: bytes):
    """A message as its protobuf object (fields as attributes: ``msg.transforms[0].translation.x``)."""
    return message_class(schema_name, schema_data).FromString(data)
