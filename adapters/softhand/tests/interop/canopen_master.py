"""python-canopen as an independent CANopen master of the simulated SoftHand.

Run by `tests/python_canopen.rs` against the socketcand bridge of ergo-hal-sim:

    python3 canopen_master.py HOST PORT NODE TARGET

It resets the node and waits for its boot-up, reads the identity (0x1018)
and the device type, writes the configuration by SDO (cyclic synchronous
position mode, position limits, current limit, heartbeat producer), starts the
node, walks the CiA 402 state machine to OPERATION ENABLED with
python-canopen's own BaseNode402, commands a target closure by SDO and waits
until the position actual value reaches it. It prints one JSON object with
what it read and saw; any failure raises (non-zero exit).
"""

import json
import sys
import threading
import time

import canopen
from canopen import objectdictionary as odm


def variable(name, index, sub, data_type):
    v = odm.ODVariable(name, index, sub)
    v.data_type = data_type
    return v


def record(name, index, members):
    r = odm.ODRecord(name, index)
    for sub, (member, data_type) in enumerate(members):
        r.add_member(variable(member, index, sub, data_type))
    return r


def dictionary():
    """The objects this master uses, typed as CiA 301/402 define them."""
    od = odm.ObjectDictionary()
    u8, u16, u32 = odm.UNSIGNED8, odm.UNSIGNED16, odm.UNSIGNED32
    i8, i16, i32 = odm.INTEGER8, odm.INTEGER16, odm.INTEGER32
    for name, index, dt in [
        ("Device type", 0x1000, u32),
        ("Error register", 0x1001, u8),
        ("Producer heartbeat time", 0x1017, u16),
        ("Controlword", 0x6040, u16),
        ("Statusword", 0x6041, u16),
        ("Modes of operation", 0x6060, i8),
        ("Modes of operation display", 0x6061, i8),
        ("Position actual value", 0x6064, i32),
        ("Max current", 0x6073, u16),
        ("Motor rated current", 0x6075, u32),
        ("Current actual value", 0x6078, i16),
        ("Target position", 0x607A, i32),
        ("Supported drive modes", 0x6502, u32),
    ]:
        od.add_object(variable(name, index, 0, dt))
    od.add_object(record("Identity", 0x1018, [
        ("Number of entries", u8), ("Vendor-ID", u32), ("Product code", u32),
        ("Revision number", u32), ("Serial number", u32)]))
    od.add_object(record("Software position limit", 0x607D, [
        ("Number of entries", u8), ("Min", i32), ("Max", i32)]))
    return od


def main():
    host, port, node_id, target = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    network = canopen.Network()
    network.connect(interface="socketcand", host=host, port=port, channel="can0")
    try:
        node = canopen.BaseNode402(node_id, dictionary())
        network.add_node(node)
        node.sdo.RESPONSE_TIMEOUT = 1.0

        # Listen for the boot-up before asking for it: python-canopen's own
        # wait_for_bootup() forgets a boot-up that arrives before it starts
        # waiting, which a fast node (or a slow Python thread) makes happen.
        booted = threading.Event()

        def on_error_control(can_id, data, timestamp):
            if data and data[0] == 0:
                booted.set()

        network.subscribe(0x700 + node_id, on_error_control)
        node.nmt.send_command(0x81)  # reset node
        if not booted.wait(5):
            raise canopen.nmt.NmtError("Timeout waiting for boot-up message")

        seen = {
            "device_type": node.sdo[0x1000].raw,
            "vendor": node.sdo[0x1018][1].raw,
            "product": node.sdo[0x1018][2].raw,
            "revision": node.sdo[0x1018][3].raw,
            "serial": node.sdo[0x1018][4].raw,
            "rated_ma": node.sdo[0x6075].raw,
        }

        node.sdo[0x607D][1].raw = 0
        node.sdo[0x607D][2].raw = 19000
        node.sdo[0x6073].raw = 600  # permille of the rated current
        node.sdo[0x1017].raw = 100
        node.nmt.wait_for_heartbeat(2)

        node.nmt.state = "OPERATIONAL"
        node.setup_402_state_machine(read_pdos=False)
        node.op_mode = "CYCLIC SYNCHRONOUS POSITION"
        seen["op_mode"] = node.op_mode
        node.sdo[0x607A].raw = node.sdo[0x6064].raw  # no jump on enabling
        node.state = "OPERATION ENABLED"
        seen["state"] = node.state
        seen["statusword"] = node.statusword

        node.sdo[0x607A].raw = target
        deadline = time.monotonic() + 20.0
        position = node.sdo[0x6064].raw
        while abs(position - target) > 200:
            if time.monotonic() > deadline:
                raise RuntimeError(f"closure {position}, target {target}")
            time.sleep(0.05)
            position = node.sdo[0x6064].raw
        seen["position"] = position
        seen["current_permille"] = node.sdo[0x6078].raw
        seen["heartbeat_state"] = node.nmt.state
        print(json.dumps(seen))
    finally:
        network.disconnect()


if __name__ == "__main__":
    main()
