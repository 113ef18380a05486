#!/usr/bin/python3
"""Validate fitbench's JSON documents against the JSON Schemas in schema/.

Usage: tools/validate_schemas.py [--schemas DIR] [--skip-unmarked] PATH...

Every PATH is a JSON file or a folder (searched recursively for *.json, in sorted order). A
document names its kind in its top-level "schema" field ("fit", "refine", "tables", "nist"); it is
validated against the schema of that kind found in DIR (default: schema/ next to this tools/
folder), whose `properties.schema.const` names the kind. A JSON without a top-level "schema" field
is an error, unless --skip-unmarked is given (then it is listed as "skip").

Before any document, every schema is checked against the draft 2020-12 meta-schema
(Draft202012Validator.check_schema) and every "$ref" in it is resolved. References are resolved
only among the schemas of DIR, by their "$id"s (the host fitbench.invalid is a placeholder): nothing
is fetched from the network or read from outside DIR. Formats are checked (format_checker).

Documents are parsed strictly: NaN and Infinity literals (which fitbench never writes; it writes
null) and duplicate keys are errors.

Output, one line per file, in path order:
  ok  PATH
  FAIL PATH: POINTER: MESSAGE      one line per error (sorted by pointer, then message); POINTER is
                                   the JSON pointer of the offending value, "(root)" for the document
  skip PATH: ...                   with --skip-unmarked, a JSON without "schema"
and a summary line last. Exit status: 0 when every document validates, 1 when one does not, 2 for
a usage error, an invalid schema folder, or python3-jsonschema missing
(Debian: apt-get install python3-jsonschema). Works with jsonschema 4.10 (Debian 12, RefResolver)
and with 4.18 or later (the `referencing` registry).
"""
import argparse
import json
import os
import sys
import urllib.parse

try:
    import jsonschema
    from jsonschema import Draft202012Validator
    from jsonschema.exceptions import best_match
except ImportError:
    sys.stderr.write(
        "validate_schemas.py: python3-jsonschema is missing: apt-get install python3-jsonschema "
        "(or pip install jsonschema)\n"
    )
    sys.exit(2)

try:  # jsonschema >= 4.18 resolves references through a `referencing` registry
    import referencing
    import referencing.jsonschema
except ImportError:
    referencing = None

EXIT_OK, EXIT_INVALID, EXIT_USAGE = 0, 1, 2
META_SCHEMA = "https://json-schema.org/draft/2020-12/schema"
MAX_MESSAGE = 300  # characters of one error message (instances can be large)


class SchemaSetError(Exception):
    """The schema folder cannot be used."""


def default_schema_dir():
    return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "schema")


def strict_object(pairs):
    keys = [k for k, _ in pairs]
    duplicates = sorted({k for k in keys if keys.count(k) > 1})
    if duplicates:
        raise ValueError("duplicate key%s %s" % ("s" if len(duplicates) > 1 else "", ", ".join(map(repr, duplicates))))
    return dict(pairs)


def reject_constant(name):
    raise ValueError("%s is not JSON (fitbench writes a non-finite number as null)" % name)


def load_json(path):
    with open(path, "rb") as f:
        data = f.read()
    return json.loads(data.decode("utf-8"), object_pairs_hook=strict_object, parse_constant=reject_constant)


def refuse_remote(uri):
    raise jsonschema.RefResolutionError("not fetched (only the schemas of the schema folder are used): %s" % uri)


class SchemaSet:
    """The schemas of one folder, by kind and by $id, with local-only reference resolution."""

    def __init__(self, directory):
        if not os.path.isdir(directory):
            raise SchemaSetError("%s: no such folder" % directory)
        names = sorted(n for n in os.listdir(directory) if n.endswith(".schema.json"))
        if not names:
            raise SchemaSetError("%s: no *.schema.json files" % directory)
        self.by_id, self.by_kind, self.files = {}, {}, {}
        problems = []
        for name in names:
            path = os.path.join(directory, name)
            try:
                schema = load_json(path)
            except (OSError, ValueError) as e:
                problems.append("%s: not readable JSON: %s" % (path, e))
                continue
            try:
                Draft202012Validator.check_schema(schema)
            except jsonschema.SchemaError as e:
                problems.append("%s: not a valid draft 2020-12 schema: %s: %s" % (path, pointer(e.absolute_path), short(e.message)))
                continue
            if schema.get("$schema") != META_SCHEMA:
                problems.append("%s: $schema must be %s" % (path, META_SCHEMA))
                continue
            sid = schema.get("$id")
            if not isinstance(sid, str) or not urllib.parse.urlsplit(sid).scheme:
                problems.append("%s: needs an absolute $id" % path)
                continue
            kind = schema.get("properties", {}).get("schema", {}).get("const")
            if not isinstance(kind, str):
                problems.append("%s: properties.schema.const must name the document kind" % path)
                continue
            if sid in self.by_id:
                problems.append("%s: $id %s is also the $id of %s" % (path, sid, self.files[sid]))
                continue
            if kind in self.by_kind:
                problems.append("%s: kind %r is also described by %s" % (path, kind, self.files[self.by_kind[kind]["$id"]]))
                continue
            self.by_id[sid] = schema
            self.by_kind[kind] = schema
            self.files[sid] = path
        if problems:
            raise SchemaSetError("\n".join(problems))
        if referencing is not None:
            resources = [
                (sid, referencing.Resource.from_contents(s, default_specification=referencing.jsonschema.DRAFT202012))
                for sid, s in self.by_id.items()
            ]
            # No `retrieve` function: a reference outside these schemas (and the JSON Schema meta-schemas
            # bundled with jsonschema, as RefResolver also has them) is unresolvable, never fetched.
            try:
                from jsonschema_specifications import REGISTRY as bundled
            except ImportError:
                bundled = referencing.Registry()
            self.registry = bundled.with_resources(resources)
        self.format_checker = Draft202012Validator.FORMAT_CHECKER
        self.validators = {kind: self._validator(schema) for kind, schema in self.by_kind.items()}
        unresolved = []
        for sid, schema in sorted(self.by_id.items()):
            for where, ref in refs_of(schema):
                if not self._resolves(sid, ref):
                    unresolved.append("%s: %s: $ref %r does not resolve among the schemas of %s" % (self.files[sid], where, ref, directory))
        if unresolved:
            raise SchemaSetError("\n".join(unresolved))

    def _validator(self, schema):
        if referencing is not None:
            return Draft202012Validator(schema, registry=self.registry, format_checker=self.format_checker)
        return Draft202012Validator(schema, resolver=self._resolver(schema), format_checker=self.format_checker)

    def _resolver(self, schema):
        handlers = {scheme: refuse_remote for scheme in ("http", "https", "ftp", "file", "urn", "data")}
        return jsonschema.RefResolver(base_uri=schema["$id"], referrer=schema, store=dict(self.by_id), handlers=handlers)

    def _resolves(self, base, ref):
        try:
            if referencing is not None:
                self.registry.resolver(base_uri=base).lookup(ref)
            else:
                self._resolver(self.by_id[base]).resolve(urllib.parse.urljoin(base, ref))
            return True
        except Exception:  # the libraries raise several kinds (Unresolvable, RefResolutionError, LookupError)
            return False


def refs_of(node, where=""):
    """(JSON pointer, value) of every $ref in a schema (these schemas have no nested $id)."""
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "$ref" and isinstance(value, str):
                yield (where or "(root)"), value
            elif key not in ("const", "enum", "examples", "default"):
                yield from refs_of(value, where + "/" + escape(key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from refs_of(value, where + "/" + str(i))


def escape(token):
    return str(token).replace("~", "~0").replace("/", "~1")


def pointer(path):
    tokens = list(path)
    return "/" + "/".join(escape(t) for t in tokens) if tokens else "(root)"


def short(message):
    message = " ".join(message.split())
    return message if len(message) <= MAX_MESSAGE else message[: MAX_MESSAGE - 3] + "..."


def leaf(error):
    """The most specific error under anyOf/oneOf (whose own message says only 'not valid under any')."""
    return best_match([error]) if error.context else error


def summary_of(instance):
    if isinstance(instance, dict):
        return "an object with %d key%s" % (len(instance), "" if len(instance) == 1 else "s")
    if isinstance(instance, list):
        return "an array of %d item%s" % (len(instance), "" if len(instance) == 1 else "s")
    return None


def message_of(error):
    """The error's message, a large object or array in it replaced by a summary (the pointer locates it)."""
    if error.validator == "not" and error.validator_value == {}:  # the schemas' idiom for a key this variant never writes
        return "not allowed here (the writer does not write this key in this variant)"
    message = error.message
    summary = summary_of(error.instance)
    shown = repr(error.instance)
    if summary and len(shown) > 80 and shown in message:
        message = message.replace(shown, summary)
    return short(message)


def document_errors(validator, document):
    lines = set()
    for error in validator.iter_errors(document):
        e = leaf(error)
        lines.add((pointer(e.absolute_path), message_of(e)))
    return sorted(lines)


def collect(paths):
    """The JSON files under `paths` (a file given by name is taken whatever its extension)."""
    found, seen = [], set()

    def add(path):
        key = os.path.realpath(path)
        if key not in seen:
            seen.add(key)
            found.append(path)

    for p in paths:
        if os.path.isdir(p):
            for root, dirs, files in os.walk(p):
                dirs.sort()
                for name in sorted(files):
                    if name.endswith(".json"):
                        add(os.path.join(root, name))
        elif os.path.isfile(p):
            add(p)
        else:
            raise FileNotFoundError(p)
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Validate fitbench JSON documents (fit, refine, tables, nist) against schema/*.schema.json.")
    parser.add_argument("--schemas", default=default_schema_dir(), metavar="DIR",
                        help="folder of the *.schema.json files (default: %(default)s)")
    parser.add_argument("--skip-unmarked", action="store_true",
                        help="skip JSON files without a top-level \"schema\" field instead of failing them")
    parser.add_argument("paths", nargs="+", metavar="PATH", help="JSON file or folder (searched recursively for *.json)")
    args = parser.parse_args(argv)

    try:
        schemas = SchemaSet(args.schemas)
    except SchemaSetError as e:
        sys.stderr.write("validate_schemas.py: the schemas cannot be used:\n%s\n" % e)
        return EXIT_USAGE
    try:
        files = collect(args.paths)
    except FileNotFoundError as e:
        sys.stderr.write("validate_schemas.py: %s: no such file or folder\n" % e)
        return EXIT_USAGE
    if not files:
        sys.stderr.write("validate_schemas.py: no JSON files under %s\n" % " ".join(args.paths))
        return EXIT_USAGE

    ok = failed = skipped = 0
    for path in files:
        try:
            document = load_json(path)
        except (OSError, UnicodeDecodeError, ValueError) as e:
            print("FAIL %s: (root): not valid JSON: %s" % (path, short(str(e))))
            failed += 1
            continue
        if not isinstance(document, dict) or "schema" not in document:
            if args.skip_unmarked:
                print("skip %s: no top-level \"schema\" field (not a fitbench document)" % path)
                skipped += 1
            else:
                print("FAIL %s: (root): no top-level \"schema\" field (give --skip-unmarked to skip such files)" % path)
                failed += 1
            continue
        kind = document["schema"]
        validator = schemas.validators.get(kind) if isinstance(kind, str) else None
        if validator is None:
            print("FAIL %s: /schema: unknown kind %s (known: %s)" % (path, json.dumps(kind), ", ".join(sorted(schemas.by_kind))))
            failed += 1
            continue
        errors = document_errors(validator, document)
        if errors:
            failed += 1
            for where, message in errors:
                print("FAIL %s: %s: %s" % (path, where, message))
        else:
            ok += 1
            print("ok  %s" % path)
    total = ok + failed + skipped
    print("%d file%s: %d ok, %d failed%s (schemas: %s)" % (
        total, "" if total == 1 else "s", ok, failed, ", %d skipped" % skipped if args.skip_unmarked else "",
        ", ".join("%s=%s" % (k, os.path.basename(schemas.files[s["$id"]])) for k, s in sorted(schemas.by_kind.items()))))
    return EXIT_OK if failed == 0 else EXIT_INVALID


if __name__ == "__main__":
    sys.exit(main())
