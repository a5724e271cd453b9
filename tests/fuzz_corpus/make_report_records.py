#!/usr/bin/env python3
"""The report_dir corpus: a compact record of results/ cut to its first N iterations (metadata,
events and every other message before the cut kept) and written with uncompressed chunks, so
byte mutations reach the JSON the report analyses:
python3 make_report_records.py results/airborne-first-look/runs/hopper-oc-s30.mcap report/hopper-oc-s30.mcap 8"""
import sys
from mcap.reader import make_reader
from mcap.writer import Writer, CompressionType

src, dst, keep = sys.argv[1], sys.argv[2], int(sys.argv[3])
with open(src, "rb") as f, open(dst, "wb") as out:
    r = make_reader(f)
    w = Writer(out, compression=CompressionType.NONE, use_chunking=True)
    w.start(profile="", library="deoc-harness corpus (compact record, first iterations, uncompressed)")
    for m in r.iter_metadata():
        w.add_metadata(m.name, m.metadata)
    schemas, channels, iterations = {}, {}, 0
    for schema, channel, message in r.iter_messages(log_time_order=True):
        if channel.topic == "/train/iteration":
            iterations += 1
            if iterations > keep:
                continue
        elif iterations >= keep and channel.topic != "/event":
            continue
        if schema.id not in schemas:
            schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
        if channel.id not in channels:
            channels[channel.id] = w.register_channel(channel.topic, channel.message_encoding, schemas[schema.id], channel.metadata)
        w.add_message(channels[channel.id], message.log_time, message.data, message.publish_time, message.sequence)
    w.finish()
