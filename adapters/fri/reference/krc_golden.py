#!/usr/bin/env python3
"""Independent reference for ergo-fri's KRC FRI codec (fact sheet fri.md §4).

Packs a measurement (tFriMsrData, 916 B) and a command (tFriCmdData, 376 B)
with Python's struct module from the layout in the fact sheet, and writes
tests/golden/krc_{msr,cmd}.bin plus krc_{msr,cmd}.txt (`name value...`).
Every value is exactly representable as an IEEE-754 single.
"""
import pathlib
import struct

OUT = pathlib.Path(__file__).resolve().parent.parent / "tests" / "golden"

# (name, struct code, count); '<' = little-endian, no implicit padding.
HEADER = [("sendSeqCount", "H", 1), ("reflSeqCount", "H", 1), ("packetSize", "H", 1), ("datagramId", "H", 1)]
KRL = [("realData", "f", 16), ("intData", "i", 16), ("boolData", "H", 1), ("fill", "H", 1)]
INTF = [
    ("timestamp", "f", 1), ("state", "H", 1), ("quality", "H", 1),
    ("desiredMsrSampleTime", "f", 1), ("desiredCmdSampleTime", "f", 1), ("safetyLimits", "f", 1),
    ("answerRate", "f", 1), ("latency", "f", 1), ("jitter", "f", 1), ("missRate", "f", 1), ("missCounter", "I", 1),
]
ROBOT_STATE = [("power", "H", 1), ("control", "H", 1), ("error", "H", 1), ("warning", "H", 1), ("temperature", "f", 7)]
ROBOT_DATA = [
    ("msrJntPos", "f", 7), ("cmdJntPos", "f", 7), ("cmdJntPosFriOffset", "f", 7),
    ("msrJntTrq", "f", 7), ("estExtJntTrq", "f", 7), ("gravity", "f", 7),
    ("msrCartPos", "f", 12), ("cmdCartPos", "f", 12), ("cmdCartPosFriOffset", "f", 12),
    ("estExtTcpFT", "f", 6), ("jacobian", "f", 42), ("massMatrix", "f", 49),
]
COMMAND = [
    ("cmdFlags", "I", 1), ("jntPos", "f", 7), ("cartPos", "f", 12), ("addJntTrq", "f", 7),
    ("addTcpFT", "f", 6), ("jntStiffness", "f", 7), ("jntDamping", "f", 7),
    ("cartStiffness", "f", 6), ("cartDamping", "f", 6),
]


def values(layout, fixed):
    """Distinct, f32-exact values for every field not in `fixed`."""
    out, k = {}, 1
    for name, code, n in layout:
        if name in fixed:
            out[name] = fixed[name]
        elif code == "f":
            out[name] = [k + 0.25 * i for i in range(n)]
        elif code == "i":
            out[name] = [-(k * 100) - i for i in range(n)]
        else:
            out[name] = [(k * 7 + i) & 0xFFFF for i in range(n)]
        k += 1
    return out


def pack(layout, vals):
    fmt = "<" + "".join(f"{n}{c}" for _, c, n in layout)
    flat = [x for name, _, _ in layout for x in vals[name]]
    return struct.pack(fmt, *flat)


def write(stem, layout, fixed, size):
    vals = values(layout, fixed)
    data = pack(layout, vals)
    assert len(data) == size, (stem, len(data))
    (OUT / f"{stem}.bin").write_bytes(data)
    lines = [name + " " + " ".join(repr(x) for x in vals[name]) for name, _, _ in layout]
    (OUT / f"{stem}.txt").write_text("\n".join(lines) + "\n")
    print(stem, len(data), "B")


OUT.mkdir(parents=True, exist_ok=True)
head = {"sendSeqCount": [65535], "reflSeqCount": [4321], "fill": [0]}
write("krc_msr", HEADER + KRL + INTF + ROBOT_STATE + ROBOT_DATA,
      {**head, "packetSize": [916], "datagramId": [0x2006], "state": [2], "quality": [3], "control": [3]}, 916)
write("krc_cmd", HEADER + KRL + COMMAND,
      {**head, "packetSize": [376], "datagramId": [0x1005], "cmdFlags": [0x1 | 0x4 | 0x10]}, 376)
