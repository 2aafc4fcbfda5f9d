"""Reference frames from python-canopen (an independent CANopen stack).

    pip install canopen python-can && python3 adapters/softhand/refgen/canopen_frames.py

python-canopen's SDO client talks to its own SDO server (a LocalNode) over
python-can's virtual bus; a third bus records every frame. NMT, SYNC and EMCY
frames come from python-canopen's producers, PDO data from its PDO packing, heartbeats from its producer (started by
the write of 0x1017, one frame per NMT state).
Writes tests/data/canopen_frames.json: [{"what", "id", "data"}], data in hex.
"""

import json
import os
import time

import can
import canopen
from canopen import objectdictionary as odm

NODE = 5
U8, U16, U32 = odm.UNSIGNED8, odm.UNSIGNED16, odm.UNSIGNED32
I8, I16, I32 = odm.INTEGER8, odm.INTEGER16, odm.INTEGER32


def variable(name, index, sub, data_type, value=None, access="rw"):
    v = odm.ODVariable(name, index, sub)
    v.data_type = data_type
    v.access_type = access
    if value is not None:
        v.default = value
        v.value = value
    return v


def record(name, index, members):
    r = odm.ODRecord(name, index)
    for sub, (member, data_type, value) in enumerate(members):
        r.add_member(variable(member, index, sub, data_type, value))
    return r


def dictionary():
    od = odm.ObjectDictionary()
    for name, index, dt, value, access in [
        ("Device type", 0x1000, U32, 0x00020192, "ro"),
        ("Producer heartbeat time", 0x1017, U16, 0, "rw"),
        ("Abort connection option code", 0x6007, I16, 1, "rw"),
        ("Controlword", 0x6040, U16, 0, "rw"),
        ("Statusword", 0x6041, U16, 0x0237, "ro"),
        ("Modes of operation", 0x6060, I8, 0, "rw"),
        ("Modes of operation display", 0x6061, I8, 8, "ro"),
        ("Position actual value", 0x6064, I32, -1234, "ro"),
        ("Max current", 0x6073, U16, 1000, "rw"),
        ("Current actual value", 0x6078, I16, -250, "ro"),
        ("Target position", 0x607A, I32, 0, "rw"),
    ]:
        od.add_object(variable(name, index, 0, dt, value, access))
    od.add_object(record("Consumer heartbeat time", 0x1016, [
        ("Number of entries", U8, 1), ("Consumer 1", U32, 0)]))
    od.add_object(record("Identity", 0x1018, [
        ("Number of entries", U8, 4), ("Vendor-ID", U32, 0x00000E60),
        ("Product code", U32, 0x5348), ("Revision number", U32, 0x00020001),
        ("Serial number", U32, 0x00010001)]))
    for comm, mapping, cob in [(0x1400, 0x1600, 0x200 + NODE), (0x1800, 0x1A00, 0x180 + NODE)]:
        od.add_object(record(f"PDO communication {comm:04X}", comm, [
            ("Highest sub-index", U8, 2), ("COB-ID", U32, cob), ("Transmission type", U8, 1)]))
        od.add_object(record(f"PDO mapping {mapping:04X}", mapping,
                             [("Number of entries", U8, 0)] + [(f"Entry {k}", U32, 0) for k in range(1, 9)]))
    return od


def main():
    out = []
    channel = "ergo-refgen"
    recorder = can.Bus(interface="virtual", channel=channel)
    master_net, slave_net = canopen.Network(), canopen.Network()
    master_net.connect(interface="virtual", channel=channel)
    slave_net.connect(interface="virtual", channel=channel)
    local = slave_net.create_node(NODE, dictionary())
    remote = canopen.RemoteNode(NODE, dictionary())
    master_net.add_node(remote)

    def record_frames(what):
        """Every frame for 0.3 s; a repeated heartbeat only once."""
        deadline = time.monotonic() + 0.3
        while (left := deadline - time.monotonic()) > 0:
            msg = recorder.recv(timeout=left)
            if msg is None:
                break
            frame = {"what": what, "id": msg.arbitration_id, "data": msg.data.hex()}
            if msg.arbitration_id == 0x700 + NODE:
                frame["what"] = "heartbeat"
                if frame in out:
                    continue
            out.append(frame)

    for what, index, sub, value in [
        ("sdo write i8 0x6060 = 8", 0x6060, None, 8),
        ("sdo write u16 0x6073 = 750", 0x6073, None, 750),
        ("sdo write i32 0x607A = -1234", 0x607A, None, -1234),
        ("sdo write u16 0x1017 = 10", 0x1017, None, 10),
        ("sdo write u32 0x1016:1 = 0x00010032", 0x1016, 1, 0x00010032),
        ("sdo write i16 0x6007 = 2", 0x6007, None, 2),
    ]:
        var = remote.sdo[index] if sub is None else remote.sdo[index][sub]
        var.raw = value
        record_frames(what)
    for what, index, sub in [
        ("sdo read u32 0x1000", 0x1000, None),
        ("sdo read u32 0x1018:1", 0x1018, 1),
        ("sdo read i8 0x6061", 0x6061, None),
        ("sdo read i32 0x6064", 0x6064, None),
        ("sdo read i16 0x6078", 0x6078, None),
    ]:
        var = remote.sdo[index] if sub is None else remote.sdo[index][sub]
        _ = var.raw
        record_frames(what)
    # Aborts from python-canopen's server: unknown object, read-only object.
    try:
        remote.sdo.upload(0x3000, 0)
    except canopen.SdoAbortedError:
        pass
    record_frames("sdo read of a missing object 0x3000")
    try:
        remote.sdo.download(0x6041, 0, b"\x00\x00")
    except canopen.SdoAbortedError:
        pass
    record_frames("sdo write of read-only 0x6041")

    for cs in [0x01, 0x02, 0x80, 0x81, 0x82]:
        remote.nmt.send_command(cs)
        record_frames(f"nmt command {cs:#04x}")
    master_net.sync.transmit()
    record_frames("sync")
    master_net.sync.transmit(7)
    record_frames("sync counter 7")
    local.emcy.send(0x2310, 0x03, b"\x01\x02\x03\x04\x05")
    record_frames("emcy over-current")
    local.emcy.reset(0x00)
    record_frames("emcy reset")

    # PDO packing: the hand's TPDO1 and RPDO1 mappings.
    tpdo = remote.tpdo[1]
    tpdo.clear()
    for index in (0x6041, 0x6064, 0x6078):
        tpdo.add_variable(index)
    tpdo[0x6041].raw = 0x0237
    tpdo[0x6064].raw = -1234
    tpdo[0x6078].raw = -250
    out.append({"what": "tpdo1 statusword 0x0237 position -1234 current -250",
                "id": 0x180 + NODE, "data": bytes(tpdo.data).hex()})
    rpdo = remote.rpdo[1]
    rpdo.clear()
    for index in (0x6040, 0x607A):
        rpdo.add_variable(index)
    rpdo[0x6040].raw = 0x000F
    rpdo[0x607A].raw = 19000
    out.append({"what": "rpdo1 controlword 0x000F target 19000",
                "id": 0x200 + NODE, "data": bytes(rpdo.data).hex()})

    local.nmt.stop_heartbeat()
    master_net.disconnect()
    slave_net.disconnect()
    recorder.shutdown()
    path = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "canopen_frames.json")
    with open(path, "w") as f:
        json.dump({"generator": f"python-canopen {canopen.__version__}, python-can {can.__version__}",
                   "frames": out}, f, indent=1)
        f.write("\n")
    print(f"{len(out)} frames -> {os.path.normpath(path)}")


if __name__ == "__main__":
    main()
