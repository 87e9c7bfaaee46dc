"""Compares every protobuf message type of an MCAP file's schemas with the descriptors Foxglove
publishes (the PyPI package `foxglove-schemas-protobuf`, and `protobuf`'s own well-known types
for `google.protobuf.*`), field by field: name, number, type, label and type name; and every
enum by its values' names and numbers. Prints one JSON document:

  {"schemas": [...], "types": [...], "mismatches": [...], "self_check": true}

`self_check` says that the comparison reports a changed field number, type and type name (so
an empty `mismatches` means something).

Usage: check_foxglove_schemas.py FILE.mcap
"""

import importlib
import json
import pkgutil
import sys

import foxglove_schemas_protobuf
from google.protobuf import descriptor_pb2, descriptor_pool
from mcap.reader import make_reader


def official_pool():
    """The default pool after importing every module of the official package."""
    for m in pkgutil.iter_modules(foxglove_schemas_protobuf.__path__):
        if m.name.endswith("_pb2"):
            importlib.import_module(f"foxglove_schemas_protobuf.{m.name}")
    return descriptor_pool.Default()


def fields_of(msg):
    """(name, number, type, label, type name) of each field, by number."""
    return sorted(
        (f.name, f.number, f.type, f.label, f.type_name.lstrip("."))
        for f in msg.field
    )


def walk(package, messages, enums, out_msgs, out_enums):
    """Collects messages and enums by full name, nested ones included."""
    for m in messages:
        name = f"{package}.{m.name}" if package else m.name
        out_msgs[name] = m
        walk(name, m.nested_type, m.enum_type, out_msgs, out_enums)
    for e in enums:
        name = f"{package}.{e.name}" if package else e.name
        out_enums[name] = e


def official_proto(pool, full_name):
    """The official descriptor of a message or enum as a proto, or None."""
    for find, proto in (
        (pool.FindMessageTypeByName, descriptor_pb2.DescriptorProto),
        (pool.FindEnumTypeByName, descriptor_pb2.EnumDescriptorProto),
    ):
        try:
            d = find(full_name)
        except KeyError:
            continue
        p = proto()
        d.CopyToProto(p)
        return p
    return None


def compare_message(name, ours, theirs):
    problems = []
    a, b = fields_of(ours), fields_of(theirs)
    if a != b:
        ours_by = {f[0]: f for f in a}
        theirs_by = {f[0]: f for f in b}
        for n in sorted(set(ours_by) | set(theirs_by)):
            if ours_by.get(n) != theirs_by.get(n):
                problems.append(
                    f"{name}.{n}: file has {ours_by.get(n)}, official has {theirs_by.get(n)}"
                )
    return problems


def compare_enum(name, ours, theirs):
    a = sorted((v.name, v.number) for v in ours.value)
    b = sorted((v.name, v.number) for v in theirs.value)
    return [] if a == b else [f"{name}: file has values {a}, official has {b}"]


def compare(pool, msgs, enums):
    mismatches = []
    for name, m in sorted(msgs.items()):
        theirs = official_proto(pool, name)
        if not isinstance(theirs, descriptor_pb2.DescriptorProto):
            mismatches.append(f"{name}: no official message of that name")
            continue
        mismatches += compare_message(name, m, theirs)
        # Nested types the official message has and the file lacks.
        for n in theirs.nested_type:
            if f"{name}.{n.name}" not in msgs:
                mismatches.append(f"{name}.{n.name}: official nested message missing in file")
        for e in theirs.enum_type:
            if f"{name}.{e.name}" not in enums:
                mismatches.append(f"{name}.{e.name}: official nested enum missing in file")
    for name, e in sorted(enums.items()):
        theirs = official_proto(pool, name)
        if not isinstance(theirs, descriptor_pb2.EnumDescriptorProto):
            mismatches.append(f"{name}: no official enum of that name")
            continue
        mismatches += compare_enum(name, e, theirs)
    return mismatches


def self_check(pool):
    """A copy of an official message with one field changed in each compared attribute must be
    reported."""
    ok = True
    theirs = official_proto(pool, "foxglove.FrameTransform")
    for change in ("number", "type", "type_name", "label", "name"):
        mutated = descriptor_pb2.DescriptorProto()
        mutated.CopyFrom(theirs)
        f = next(f for f in mutated.field if f.name == "translation")
        if change == "number":
            f.number += 100
        elif change == "type":
            f.type = descriptor_pb2.FieldDescriptorProto.TYPE_BYTES
        elif change == "type_name":
            f.type_name = ".foxglove.Point3"
        elif change == "label":
            f.label = descriptor_pb2.FieldDescriptorProto.LABEL_REPEATED
        else:
            f.name = "translation_m"
        ok &= bool(compare_message("foxglove.FrameTransform", mutated, theirs))
    return ok


def main(path):
    pool = official_pool()
    msgs, enums, schemas = {}, {}, []
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        for schema in sorted(summary.schemas.values(), key=lambda s: s.name):
            if schema.encoding != "protobuf":
                continue
            schemas.append(schema.name)
            fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
            for fd in fds.file:
                walk(fd.package, fd.message_type, fd.enum_type, msgs, enums)
    json.dump(
        {
            "schemas": schemas,
            "types": sorted(msgs),
            "enums": sorted(enums),
            "mismatches": compare(pool, msgs, enums),
            "self_check": self_check(pool),
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main(sys.argv[1])
