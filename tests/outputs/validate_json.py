"""Validates adam's JSON documents against docs/result.schema.json, and checks that the schema
rejects a document with its schema_version removed, a crossing with a key misspelt and a deck
hash that is not SHA-256 hex, so that a pass means something.
Usage: validate_json.py SCHEMA DOCUMENT..."""
import copy
import json
import sys

import jsonschema


def main():
    with open(sys.argv[1]) as f:
        schema = json.load(f)
    validator = jsonschema.Draft202012Validator(schema)
    jsonschema.Draft202012Validator.check_schema(schema)
    for path in sys.argv[2:]:
        with open(path) as f:
            document = json.load(f)
        error = jsonschema.exceptions.best_match(validator.iter_errors(document))
        if error is not None:
            sys.exit(f"{path}: {error.message} at {list(error.absolute_path)}")
        for name, broken in mutations(document):
            if validator.is_valid(broken):
                sys.exit(f"{path}: the schema accepts {name}")
        print(f"{path}: valid, schema_version {document['schema_version']}")


def mutations(document):
    unversioned = copy.deepcopy(document)
    del unversioned["schema_version"]
    yield "a document without schema_version", unversioned
    crossings = document.get("crossings", document.get("closed_loop", {}).get("crossings"))
    if crossings:
        misspelt = copy.deepcopy(document)
        target = misspelt.get("crossings", misspelt.get("closed_loop", {}).get("crossings"))
        target[0]["sped"] = target[0].pop("speed")
        yield "a crossing with 'sped' for 'speed'", misspelt
    if "deck" in document:
        unhashed = copy.deepcopy(document)
        unhashed["deck"]["sha256"] = "not a hash"
        yield "a deck hash that is not SHA-256 hex", unhashed


if __name__ == "__main__":
    main()
