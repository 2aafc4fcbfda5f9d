#!/usr/bin/env python3
"""Independent reference for ergo-fri's Sunrise FRI codec.

Uses Google's protobuf library (pip install protobuf grpcio-tools) with the
same schema, proto/fri.proto, compiled by grpcio-tools' bundled protoc.

  golden.py encode   writes tests/golden/py_*.bin (datagrams encoded by
                     Python) and py_*.txt (their fields, flattened)
  golden.py decode   reads tests/golden/rust_*.bin (datagrams encoded by
                     ergo-fri), decodes each with Python and writes
                     rust_*.txt: the fields Python read, plus whether
                     Python's re-encoding is byte-identical

Variant C (2.7) datagrams are framed as u32le length | protobuf | u32le
zlib.crc32 (fact sheet fri.md section 2.4). A .txt line is `path value`,
with repeated elements as path[i], enums as numbers and doubles as repr().
"""
import importlib
import pathlib
import struct
import sys
import tempfile
import zlib

from google.protobuf import unknown_fields
from grpc_tools import protoc

HERE = pathlib.Path(__file__).resolve().parent
PROTO = HERE.parent / "proto" / "fri.proto"
OUT = HERE.parent / "tests" / "golden"


def compile_schema(text, module):
    """Compiles schema `text` into an imported Python module."""
    tmp = pathlib.Path(tempfile.mkdtemp())
    (tmp / f"{module}.proto").write_text(text)
    rc = protoc.main(["protoc", f"-I{tmp}", f"--python_out={tmp}", f"{module}.proto"])
    if rc != 0:
        sys.exit(f"protoc failed on {module}")
    sys.path.insert(0, str(tmp))
    return importlib.import_module(f"{module}_pb2")


SCHEMA = PROTO.read_text()
pb = compile_schema(SCHEMA, "fri")
# The same schema with the joint arrays packed: what a controller that packs
# them would send (the SDK accepts both forms, so must ergo-fri).
pb_packed = compile_schema(
    SCHEMA.replace('syntax = "proto2";', 'syntax = "proto2";\npackage packed;')
    .replace("repeated double value = 1;", "repeated double value = 1 [packed = true];")
    .replace("repeated DriveState driveState = 5;", "repeated DriveState driveState = 5 [packed = true];"),
    "fri_packed",
)

MONITORING_ID = 0x245142
COMMAND_ID = 0x34001


def frame(payload):
    return struct.pack("<I", len(payload)) + payload + struct.pack("<I", zlib.crc32(payload))


def unframe(datagram):
    (n,) = struct.unpack_from("<I", datagram, 0)
    payload = datagram[4 : 4 + n]
    (crc,) = struct.unpack_from("<I", datagram, 4 + n)
    assert len(datagram) == n + 8, "frame length"
    assert crc == zlib.crc32(payload), "frame CRC"
    return payload


def flatten(msg, prefix=""):
    """`path value` lines for every field set in msg, in field-number order."""
    lines = []
    for field, value in msg.ListFields():
        path = prefix + field.name
        items = list(value) if field.is_repeated else None
        for i, v in enumerate(items if items is not None else [value]):
            p = f"{path}[{i}]" if items is not None else path
            if field.type == field.TYPE_MESSAGE:
                lines += flatten(v, p + ".")
            else:
                lines.append(f"{p} {v!r}" if isinstance(v, float) else f"{p} {v}")
    return lines


def joints(jv, base):
    jv.value.extend([base + 0.1 * i for i in range(7)])


def timestamp(ts, sec=1_760_000_000, nanosec=123_456_789):
    ts.sec = sec
    ts.nanosec = nanosec


def monitoring(mod, version, state, mode, seq):
    m = mod.FRIMonitoringMessage()
    m.header.messageIdentifier = MONITORING_ID
    m.header.sequenceCounter = seq
    m.header.reflectedSequenceCounter = seq - 1
    r = m.robotInfo
    r.numberOfJoints = 7
    r.safetyState = mod.NORMAL_OPERATION
    r.driveState.extend([mod.ACTIVE] * 7)
    r.operationMode = mod.AUTOMATIC_MODE
    r.controlMode = mod.JOINT_IMPEDANCE_CONTROLMODE if mode == mod.TORQUE else mod.POSITION_CONTROLMODE
    d = m.monitorData
    joints(d.measuredJointPosition, 0.25)
    joints(d.measuredTorque, -1.5)
    if version == "1.14":
        joints(d.commandedJointPosition, 0.2501)
    joints(d.commandedTorque, -1.25)
    joints(d.externalTorque, 0.0625)
    if version == "2.7":
        d.externalForce.element.extend([1.0, -2.0, 3.5, 0.125, -0.25, 0.5])
    io = d.readIORequest.add()
    io.name, io.type, io.direction, io.digitalValue = "Group.Out1", mod.DIGITAL, mod.OUTPUT, 0xDEADBEEF
    io = d.readIORequest.add()
    io.name, io.type, io.direction, io.analogValue = "Group.AnIn", mod.ANALOG, mod.INPUT, 3.25
    if version != "1.14":
        p = d.measuredCartesianPose
        p.name = "msrCartPose"
        p.element.extend([400.0, -12.5, 600.25, 1.0, 0.0, 0.0, 0.0])
        timestamp(p.timestamp)
        d.measuredRedundancyInformation.strategy = mod.E1
        d.measuredRedundancyInformation.value = -0.75
    timestamp(d.timestamp)
    c = m.connectionInfo
    c.sessionState = state
    c.quality = mod.EXCELLENT
    c.sendPeriod = 2
    c.receiveMultiplier = 1
    i = m.ipoData
    if state in (mod.COMMANDING_WAIT, mod.COMMANDING_ACTIVE):
        joints(i.jointPosition, 0.2502)
        i.overlayType = mod.JOINT
        i.trackingPerformance = 0.96875 if state == mod.COMMANDING_ACTIVE else 0.0
    else:
        i.overlayType = mod.NO_OVERLAY
        i.trackingPerformance = 0.0
    i.clientCommandMode = mode
    if version != "1.14":
        i.cartesianPose.name = "ipoCartPose"
        i.cartesianPose.element.extend([400.5, -12.0, 600.0, 0.0, 1.0, 0.0, 0.0])
        i.redundancyInformation.strategy = mod.NONE
        i.redundancyInformation.value = 0.0
    t = m.requestedTransformations.add()
    t.name = "PBase_Tool"
    t.element.extend([1.0, 0, 0, 10.0, 0, 1.0, 0, 20.0, 0, 0, 1.0, 30.0] if version == "1.14" else [10.0, 20.0, 30.0, 0.5, 0.5, 0.5, 0.5])
    timestamp(t.timestamp, nanosec=5)
    if version != "2.7":
        m.endOfMessageData.messageLength = 0
        m.endOfMessageData.messageChecksum.crc32 = -123456
    return m


def command(mod, seq, refl, position=True, torque=False, wrench=False, io=False):
    c = mod.FRICommandMessage()
    c.header.messageIdentifier = COMMAND_ID
    c.header.sequenceCounter = seq
    c.header.reflectedSequenceCounter = refl
    if position:
        joints(c.commandData.jointPosition, -0.5)
    if torque:
        joints(c.commandData.jointTorque, 2.0)
    if wrench:
        c.commandData.cartesianWrenchFeedForward.element.extend([5.0, 0.0, -5.0, 0.5, 0.0, -0.5])
    if io:
        w = c.commandData.writeIORequest.add()
        w.name, w.type, w.direction, w.digitalValue = "Group.Out1", mod.BOOLEAN, mod.OUTPUT, 1
    return c


def cases():
    """(file stem, version, message)."""
    yield "monitoring_1_14_wait", "1.14", monitoring(pb, "1.14", pb.MONITORING_WAIT, pb.NO_COMMAND_MODE, 1)
    yield "monitoring_2_5_active", "2.5", monitoring(pb, "2.5", pb.COMMANDING_ACTIVE, pb.JOINT_POSITION, 300)
    yield "monitoring_2_7_torque_wait", "2.7", monitoring(pb, "2.7", pb.COMMANDING_WAIT, pb.TORQUE, 70000)
    yield "monitoring_2_7_packed", "2.7", monitoring(pb_packed, "2.7", pb_packed.COMMANDING_ACTIVE, pb_packed.JOINT_POSITION, 4_294_967_295)
    yield "command_2_5_position", "2.5", command(pb, 5, 300)
    yield "command_2_7_position_torque", "2.7", command(pb, 6, 70000, torque=True)
    yield "command_1_14_wrench_io", "1.14", command(pb, 7, 1, wrench=True, io=True)


# An unknown field (number 99, varint 42) and an unknown length-delimited
# field (number 98), appended: both must be skipped.
UNKNOWN_TAIL = bytes([0x98, 0x06, 42, 0x92, 0x06, 3, 1, 2, 3])


def encode():
    OUT.mkdir(parents=True, exist_ok=True)
    for stem, version, msg in cases():
        payload = msg.SerializeToString()
        datagram = frame(payload) if version == "2.7" else payload
        (OUT / f"py_{stem}.bin").write_bytes(datagram)
        (OUT / f"py_{stem}.txt").write_text("\n".join(flatten(msg)) + "\n")
        print(f"py_{stem}.bin {len(datagram)} B")
    # Unknown fields: same fields as the 2.5 monitoring message.
    _, _, msg = next(c for c in cases() if c[0] == "monitoring_2_5_active")
    payload = msg.SerializeToString() + UNKNOWN_TAIL
    parsed = pb.FRIMonitoringMessage.FromString(payload)
    assert flatten(parsed) == flatten(msg)
    (OUT / "py_monitoring_2_5_unknown_fields.bin").write_bytes(payload)
    (OUT / "py_monitoring_2_5_unknown_fields.txt").write_text("\n".join(flatten(parsed)) + "\n")


def decode():
    for path in sorted(OUT.glob("rust_*.bin")):
        datagram = path.read_bytes()
        stem = path.stem
        version = stem.split("_")[2] + "." + stem.split("_")[3]
        payload = unframe(datagram) if version == "2.7" else datagram
        kind = pb.FRIMonitoringMessage if stem.startswith("rust_monitoring") else pb.FRICommandMessage
        msg = kind.FromString(payload)
        assert len(unknown_fields.UnknownFieldSet(msg)) == 0, f"{path.name}: unknown fields"
        lines = flatten(msg)
        lines.append(f"python_reencoding_identical {msg.SerializeToString() == payload}")
        lines.append(f"datagram_len {len(datagram)}")
        path.with_suffix(".txt").write_text("\n".join(lines) + "\n")
        print(f"{path.name}: {len(lines)} lines")


if __name__ == "__main__":
    {"encode": encode, "decode": decode}[sys.argv[1]]()
