#!/usr/bin/env python3
"""Writes the hostile MCAP seeds of the fuzz corpus: one zstd chunk whose first record claims
a length of 2^60 bytes (hostile-len60.mcap) or 2^64 - 1 (hostile-lenmax.mcap). Run from this folder."""
import struct, zlib, zstandard

MAGIC = b"\x89MCAP0\r\n"

def record(op, body):
    return bytes([op]) + struct.pack("<Q", len(body)) + body

def string(s):
    b = s.encode()
    return struct.pack("<I", len(b)) + b

def hostile(length):
    inner = bytes([0x05]) + struct.pack("<Q", length) + b"\x01\x00" + b"\x00" * 22
    packed = zstandard.ZstdCompressor().compress(inner)
    chunk = struct.pack("<QQQI", 0, 0, len(inner), zlib.crc32(inner)) + string("zstd") + struct.pack("<Q", len(packed)) + packed
    data = MAGIC + record(0x01, string("") + string("fuzz")) + record(0x06, chunk)
    data += record(0x0F, struct.pack("<I", 0))
    data += record(0x02, struct.pack("<QQI", 0, 0, 0)) + MAGIC
    return data

open("mcap/hostile-len60.mcap", "wb").write(hostile(1 << 60))
open("mcap/hostile-lenmax.mcap", "wb").write(hostile((1 << 64) - 1))
