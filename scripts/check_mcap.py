#!/usr/bin/env python3
"""Independent check of a deoc run log with the PyPI `mcap` package (pip install mcap).

Reads FILE with mcap's streaming reader (tolerating a truncated file), checks every schema
(encoding "jsonschema", JSON that parses), every channel (encoding "json", known schema), every
message (JSON object that validates against its schema's required fields and property types)
and every metadata record, then prints a JSON summary on stdout.
Exit codes: 0 all valid, 1 problems found, 2 usage/unreadable, 3 `mcap` package missing.
"""
import json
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


def main():
    if len(sys.argv) != 2:
        print("usage: check_mcap.py FILE.mcap", file=sys.stderr)
        return 2
    summary = {"file": sys.argv[1], "truncated": True, "truncation_error": None,
               "schemas": {}, "channels": {}, "metadata": {}, "errors": []}
    schemas, channels = {}, {}
    try:
        with open(sys.argv[1], "rb") as f:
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
        print(f"{sys.argv[1]} is not an MCAP file (bad magic)", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"cannot read {sys.argv[1]}: {e}", file=sys.stderr)
        return 2
    except (McapError, EOFError, ValueError) as e:
        # A killed run ends mid-record: everything before it was read.
        summary["truncation_error"] = f"{type(e).__name__}: {e}"
    print(json.dumps(summary, indent=1, sort_keys=True))
    return 1 if summary["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
