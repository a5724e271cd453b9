#!/usr/bin/env python3
"""Independent check of a deoc run log with the PyPI `mcap` package (pip install mcap).

Reads FILE with mcap's streaming reader (tolerating a truncated file), checks every schema
(encoding "jsonschema", JSON that parses), every channel (encoding "json", known schema), every
message (JSON object that validates against its schema's required fields and property types)
and every metadata record, then prints a JSON summary on stdout.

A run resumed from a checkpoint is several files ("parts": RUN.mcap, RUN.part2.mcap, ...);
given any of them, every part is checked (under "parts", the first part's summary also at the
top level) and the parts are joined under "joined" as the harness joins them: part k starts
with a `resumed` event at iteration i and step g, and replaces what earlier parts logged from
iteration i on (iterations >= i, episodes that ended after step g, events of iterations >= i
other than run_start/interrupted/error/resumed, other messages with an `iteration` >= i).
Exit codes: 0 all valid, 1 problems found, 2 usage/unreadable, 3 `mcap` package missing.
"""
import json
import os
import re
import sys

try:
    from mcap.exceptions import InvalidMagic, McapError
    from mcap.records import Channel, Footer, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader
except ImportError:
    print("check_mcap.py needs the PyPI package `mcap`: run `pip install mcap`", file=sys.stderr)
    sys.exit(3)

JSON_TYPES = {
    "null": lambda v: v is None,
    "boolean": lambda v: isinstance(v, bool),
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "string": lambda v: isinstance(v, str),
    "array": lambda v: isinstance(v, list),
    "object": lambda v: isinstance(v, dict),
}


def type_errors(value, schema, where):
    """Errors of `value` against the subset of jsonschema deoc uses (type, items, minimum)."""
    errs = []
    types = schema.get("type")
    if types is not None:
        types = [types] if isinstance(types, str) else types
        if not any(JSON_TYPES[t](value) for t in types):
            return [f"{where}: {value!r} is not of type {types}"]
    if "minimum" in schema and JSON_TYPES["number"](value) and value < schema["minimum"]:
        errs.append(f"{where}: {value} < minimum {schema['minimum']}")
    if isinstance(value, list) and "items" in schema:
        for i, item in enumerate(value):
            errs += type_errors(item, schema["items"], f"{where}[{i}]")
    return errs


def message_errors(msg, schema):
    """Required keys present and every listed property of the right type."""
    errs = [f"missing required field {k}" for k in schema.get("required", []) if k not in msg]
    for key, prop in schema.get("properties", {}).items():
        if key in msg:
            errs += type_errors(msg[key], prop, key)
    return errs


PART = re.compile(r"^(?P<stem>.+?)(?:\.part(?P<n>[0-9]+))?\.mcap$")
LIFECYCLE = {"run_start", "interrupted", "error", "resumed"}


def part_files(path):
    """(part number, path) of every part of the run `path` belongs to, in order."""
    folder, name = os.path.split(path)
    m = PART.match(name)
    if not m:
        return [(1, path)]
    stem = m.group("stem")
    parts = []
    for other in os.listdir(folder or "."):
        o = PART.match(other)
        if o and o.group("stem") == stem:
            n = int(o.group("n") or 1)
            if n >= 2 or o.group("n") is None:
                parts.append((n, os.path.join(folder, other)))
    return sorted(parts) or [(1, path)]


def join(parts):
    """The joined record of a run's parts: lists of the decoded messages per topic."""
    joined = {"iterations": [], "episodes": [], "events": [], "other": {}, "resumed_from": []}
    for messages in parts:
        events = messages.get("/event", [])
        resumed = next((e for e in events if e.get("kind") == "resumed"), None)
        if resumed is not None and joined["iterations"] is not None:
            i, g = resumed["iteration"], resumed["global_step"]
            joined["resumed_from"].append([i, g])
            joined["iterations"] = [m for m in joined["iterations"] if m["iteration"] < i]
            joined["episodes"] = [m for m in joined["episodes"] if m["global_step"] <= g]
            joined["events"] = [e for e in joined["events"] if e["iteration"] < i or e["kind"] in LIFECYCLE]
            for topic, msgs in joined["other"].items():
                joined["other"][topic] = [m for m in msgs if not (isinstance(m.get("iteration"), int) and m["iteration"] >= i)]
        joined["iterations"] += messages.get("/train/iteration", [])
        joined["episodes"] += messages.get("/train/episode", [])
        joined["events"] += events
        for topic, msgs in messages.items():
            if topic not in ("/train/iteration", "/train/episode", "/event"):
                joined["other"].setdefault(topic, []).extend(msgs)
    return joined


def check_file(path):
    """Summary of one file and its decoded messages by topic; None if it cannot be read."""
    summary = {"file": path, "truncated": True, "truncation_error": None,
               "schemas": {}, "channels": {}, "metadata": {}, "errors": []}
    schemas, channels, decoded = {}, {}, {}
    try:
        with open(path, "rb") as f:
            for record in StreamReader(f, record_size_limit=None).records:
                if isinstance(record, Schema):
                    info = {"name": record.name, "encoding": record.encoding, "parses": False}
                    if record.encoding != "jsonschema":
                        summary["errors"].append(f"schema {record.name}: encoding {record.encoding}")
                    try:
                        schemas[record.id] = json.loads(record.data)
                        info["parses"] = True
                    except ValueError as e:
                        summary["errors"].append(f"schema {record.name}: not JSON ({e})")
                    summary["schemas"][record.name] = info
                elif isinstance(record, Channel):
                    channels[record.id] = record
                    if record.topic not in summary["channels"]:
                        summary["channels"][record.topic] = {
                            "message_encoding": record.message_encoding,
                            "schema": None, "messages": 0, "invalid": 0}
                    if record.message_encoding != "json":
                        summary["errors"].append(f"channel {record.topic}: encoding {record.message_encoding}")
                elif isinstance(record, Message):
                    chan = channels.get(record.channel_id)
                    if chan is None:
                        summary["errors"].append(f"message on unknown channel {record.channel_id}")
                        continue
                    entry = summary["channels"][chan.topic]
                    entry["messages"] += 1
                    schema = schemas.get(chan.schema_id)
                    entry["schema"] = schema.get("title") if schema else None
                    try:
                        msg = json.loads(record.data)
                        errs = message_errors(msg, schema or {}) if isinstance(msg, dict) else ["not an object"]
                        if isinstance(msg, dict):
                            decoded.setdefault(chan.topic, []).append(msg)
                    except ValueError as e:
                        errs = [f"not JSON ({e})"]
                    if errs:
                        entry["invalid"] += 1
                        summary["errors"].append(f"{chan.topic} message {record.sequence}: {errs}")
                elif isinstance(record, Metadata):
                    summary["metadata"][record.name] = dict(record.metadata)
                    if record.name == "config":
                        # deoc writes one key per setting, each value the setting's JSON text.
                        for key, text in record.metadata.items():
                            try:
                                json.loads(text)
                            except ValueError:
                                summary["errors"].append(f"config setting {key}: value is not JSON")
                elif isinstance(record, Footer):
                    summary["truncated"] = False
    except InvalidMagic:
        print(f"{path} is not an MCAP file (bad magic)", file=sys.stderr)
        return None, None
    except OSError as e:
        print(f"cannot read {path}: {e}", file=sys.stderr)
        return None, None
    except (McapError, EOFError, ValueError) as e:
        # A killed run ends mid-record: everything before it was read.
        summary["truncation_error"] = f"{type(e).__name__}: {e}"
    return summary, decoded


def main():
    if len(sys.argv) != 2:
        print("usage: check_mcap.py FILE.mcap", file=sys.stderr)
        return 2
    files = part_files(sys.argv[1]) if os.path.exists(sys.argv[1]) else [(1, sys.argv[1])]
    summaries, decoded = [], []
    for number, path in files:
        s, d = check_file(path)
        if s is None:
            return 2
        s["part"] = number
        summaries.append(s)
        decoded.append(d)
    summary = dict(summaries[0])
    summary["errors"] = [e for s in summaries for e in s["errors"]]
    summary["parts"] = summaries
    j = join(decoded)
    summary["joined"] = {
        "parts": len(summaries),
        "truncated": summaries[-1]["truncated"],
        "resumed_from": j["resumed_from"],
        "iterations": [[m["iteration"], m["global_step"]] for m in j["iterations"]],
        "episodes": len(j["episodes"]),
        "event_kinds": [e["kind"] for e in j["events"]],
        "other_topics": {t: len(m) for t, m in j["other"].items()},
    }
    print(json.dumps(summary, indent=1, sort_keys=True))
    return 1 if summary["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
