#!/usr/bin/env python3
"""Rewrites a corpus run log with uncompressed chunks (record structure visible to byte
mutations): python3 make_uncompressed_mcap.py mcap/hopper-tdeoc.mcap mcap/hopper-tdeoc.plain.mcap"""
import sys
from mcap.reader import make_reader
from mcap.writer import Writer, CompressionType

src, dst = sys.argv[1], sys.argv[2]
with open(src, "rb") as f, open(dst, "wb") as out:
    r = make_reader(f)
    w = Writer(out, compression=CompressionType.NONE, use_chunking=True)
    w.start(profile="", library="deoc-harness corpus (uncompressed copy)")
    for m in r.iter_metadata():
        w.add_metadata(m.name, m.metadata)
    schemas, channels = {}, {}
    for schema, channel, message in r.iter_messages(log_time_order=False):
        if schema.id not in schemas:
            schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
        if channel.id not in channels:
            channels[channel.id] = w.register_channel(channel.topic, channel.message_encoding, schemas[schema.id], channel.metadata)
        w.add_message(channels[channel.id], message.log_time, message.data, message.publish_time, message.sequence)
    w.finish()
