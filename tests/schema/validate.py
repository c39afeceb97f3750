#!/usr/bin/env python3
"""Validates tubecert JSON output against the schemas of docs/schema (docs/json.md).

    validate.py SCHEMA JSONFILE [JSONFILE...]

SCHEMA is a file of docs/schema; the other *.schema.json files of its directory are the
schemas it may refer to by file name ("common.schema.json#/definitions/vector"). Exit 0 when
every file is valid, 1 with one line per error otherwise, 2 on bad usage or an unreadable file.

It uses only what python3-jsonschema 4.10 (Debian 12) offers, Draft7Validator with a
RefResolver store, and with newer jsonschema (4.18 on, where RefResolver is deprecated) the
`referencing` registry instead.
"""
import json
import os
import sys
import warnings

import jsonschema


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def validator_for(schema_path):
    directory = os.path.dirname(os.path.abspath(schema_path))
    name = os.path.basename(schema_path)
    store = {}
    for entry in sorted(os.listdir(directory)):
        if entry.endswith(".schema.json"):
            store[entry] = load(os.path.join(directory, entry))
    schema = store.get(name) or load(schema_path)
    jsonschema.Draft7Validator.check_schema(schema)
    use_registry = os.environ.get("TUBECERT_SCHEMA_RESOLVER", "") != "refresolver"
    if use_registry:
        try:
            from referencing import Registry, Resource
            from referencing.jsonschema import DRAFT7
        except ImportError:
            use_registry = False
    if use_registry:
        registry = Registry().with_resources(
            (entry, Resource.from_contents(s, default_specification=DRAFT7)) for entry, s in store.items())
        # The root's base URI is its file name, so that "other.schema.json#/..." resolves in the store.
        root = dict(schema)
        root.setdefault("$id", name)
        return jsonschema.Draft7Validator(root, registry=registry)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        resolver = jsonschema.RefResolver(base_uri=name, referrer=schema, store=store)
        return jsonschema.Draft7Validator(schema, resolver=resolver)


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    try:
        validator = validator_for(argv[1])
    except (OSError, ValueError, jsonschema.exceptions.SchemaError) as e:
        print(f"{argv[1]}: not a usable schema: {e}", file=sys.stderr)
        return 2
    status = 0
    for path in argv[2:]:
        try:
            instance = load(path)
        except (OSError, ValueError) as e:
            print(f"{path}: not readable JSON: {e}", file=sys.stderr)
            return 2
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            errors = sorted(validator.iter_errors(instance), key=lambda e: list(e.absolute_path))
        for e in errors:
            # For oneOf / anyOf, the alternative that got furthest into the value says what is wrong.
            while e.context:
                e = max(e.context, key=lambda c: len(c.absolute_path))
            where = "/".join(str(p) for p in e.absolute_path) or "(top level)"
            message = e.message if len(e.message) <= 300 else e.message[:300] + "..."
            print(f"{path}: {where}: {message}")
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
