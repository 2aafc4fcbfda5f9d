"""Decode MXTP datagrams with an independent parser: the datagram decoder of
pysio-hermes-mvn (KU Leuven's HERMES MVN module, fact sheet source S5),
driven without its sockets and message bus.

Usage: python3 pysio_peer.py FILE...   (one raw datagram per file)

Prints one line per decoded item: `<file> <kind> <index> <values...>`,
floats as exact decimal reprs of the decoded float32 values. Exits with 77
when the package is not installed, so the Rust test can skip.
"""

import importlib
import sys
import types

def ensure(name, **attrs):
    """Module `name` with `attrs` filled in where the installed core lacks them.

    pysio-hermes-mvn 0.2.1 imports framework names (a `Stream` base class,
    `NewDataDict`, `LoggingSpec`, …) that pysio-hermes 0.5 no longer has.
    Only the message bus and sockets use them; the datagram decoder driven
    here does not, so placeholders let the module import unchanged.
    """
    try:
        module = importlib.import_module(name)
    except ImportError:
        module = types.ModuleType(name)
        sys.modules[name] = module
    for key, value in attrs.items():
        if not hasattr(module, key):
            setattr(module, key, value)


try:
    import hermes.utils.time_utils  # noqa: F401  (real: the time-code conversion)

    placeholder = type("Placeholder", (), {"__init__": lambda self, *a, **k: None})
    ensure("hermes.base.stream", Stream=placeholder)
    ensure("hermes.utils.types", LoggingSpec=dict, NewDataDict=dict)
    ensure("hermes.base.nodes.producer", Producer=placeholder)
    from hermes.mvn.producer import MvnAnalyzeProducer
    from hermes.mvn.stream import MVN_JOINT_SETUP, MVN_SEGMENT_SETUP, MVN_SENSOR_SETUP
except ImportError as e:  # pragma: no cover
    print(f"pysio-hermes-mvn not installed: {e}", file=sys.stderr)
    sys.exit(77)


def peer():
    """An object with the producer's decoding methods (unchanged, taken from
    the class) and the state they read; no sockets, no message bus."""
    methods = {
        k: v
        for k, v in vars(MvnAnalyzeProducer).items()
        if k.startswith("_process") or k == "_read_bytes"
    }
    p = type("Peer", (), methods)()
    p._mvn_segment_setup = MVN_SEGMENT_SETUP["full_body"]
    p._mvn_joint_setup = MVN_JOINT_SETUP["full_body"]
    p._mvn_sensor_setup = MVN_SENSOR_SETUP["full_body"]
    p._segment_id_mapping = dict(zip(p._mvn_segment_setup.keys(), range(len(p._mvn_segment_setup))))
    p._joint_id_mapping = dict(zip(p._mvn_joint_setup.keys(), range(len(p._mvn_joint_setup))))
    p._sensor_id_mapping = dict(zip(p._mvn_sensor_setup.keys(), range(len(p._mvn_sensor_setup))))
    p._num_segments = len(p._mvn_segment_setup)
    p._num_sensors = len(p._mvn_sensor_setup)
    p._num_joints = len(p._mvn_joint_setup)
    p._xsens_sample_index = None
    p._xsens_message_start_time_s = 0.0
    p._xsens_timestep_receive_time_s = 0.0
    p.topic = "peer"
    p.published = []
    p._publish = lambda tag, process_time_s, data: p.published.append(data)
    return p


def main():
    for path in sys.argv[1:]:
        p = peer()
        p._buffer = open(path, "rb").read()
        p._process_buffer()
        name = path.rsplit("/", 1)[-1]
        for data in p.published:
            for key, d in data.items():
                kind = key.removeprefix("xsens_")
                if kind == "pose_quaternion":
                    parts = [d["position"], d["quaternion"]]
                elif kind == "pose_euler":
                    parts = [d["position"], d["euler"]]
                elif kind in ("linear_segments", "com"):
                    parts = [d["position"], d["velocity"], d["acceleration"]]
                elif kind == "angular_segments":
                    parts = [d["quaternion"], d["velocity"], d["acceleration"]]
                elif kind == "motion_trackers":
                    keys = ("quaternion", "free_acceleration", "acceleration", "gyroscope", "magnetometer")
                    parts = [d[k] for k in keys]
                elif kind == "time":
                    print(name, kind, 0, repr(float(d["timestamp_s"][0][0]) % 86400.0))
                    continue
                else:
                    continue
                # (1, items, k) arrays; the CoM's are (1, k): one item.
                parts = [x.reshape(1, -1, x.shape[-1]) for x in parts]
                for i in range(parts[0].shape[1]):
                    values = [repr(float(v)) for part in parts for v in part[0][i]]
                    print(name, kind, i, *values)


main()
