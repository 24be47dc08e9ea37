#!/usr/bin/env python3
"""Writes the seed corpus: real RTDE handshakes as UR's clients and a controller exchange them
(the byte sequences of rtde-facts.md §3 and §9). Each file = 1 control byte (chunking/protocol for
the fuzz target) + a byte stream. Run from this directory: python3 make_corpus.py"""
import os, struct

def pkg(t, payload=b""):
    return struct.pack(">HB", len(payload) + 3, ord(t)) + payload

state = ["timestamp", "actual_q", "robot_mode", "runtime_state", "actual_digital_input_bits", "joint_mode",
         "elbow_position", "output_bit_register_64", "tool_output_mode", "actual_current"]
types = ["DOUBLE", "VECTOR6D", "INT32", "UINT32", "UINT64", "VECTOR6INT32", "VECTOR3D", "BOOL", "UINT8", "VECTOR6D"]

def data_pkg():
    b = struct.pack(">B", 1) + struct.pack(">d", 12.5) + struct.pack(">6d", 0, -1.57, 1.57, -1.57, -1.57, 0)
    b += struct.pack(">iIQ", 7, 2, 0x1234) + struct.pack(">6i", 1, 2, 3, 4, 5, 6) + struct.pack(">3d", .1, .2, .3)
    b += struct.pack(">BB", 1, 0) + struct.pack(">6d", *[0.5] * 6)
    return pkg("U", b)

client = [
    pkg("V", struct.pack(">H", 2)),
    pkg("v"),
    pkg("O", struct.pack(">d", 125.0) + ",".join(state).encode()),
    pkg("I", b"input_int_register_24,input_double_register_24"),
    pkg("S"),
    pkg("U", struct.pack(">Bid", 1, 7, 0.25)),
    pkg("M", bytes([5]) + b"hello" + bytes([4]) + b"test" + bytes([3])),
    pkg("P"),
]
controller = [
    pkg("V", b"\x01"),
    pkg("v", struct.pack(">4I", 5, 11, 6, 1000)),
    pkg("O", b"\x01" + ",".join(types).encode()),
    pkg("I", b"\x01INT32,DOUBLE"),
    pkg("S", b"\x01"),
    data_pkg(),
    data_pkg(),
    pkg("M", bytes([8]) + b"watchdog" + bytes([4]) + b"RTDE" + bytes([1])),
    pkg("P", b"\x01"),
]
refusals = [pkg("V", b"\x00"), pkg("O", b"\x00DOUBLE,NOT_FOUND"), pkg("I", b"\x00INT32,IN_USE"),
            pkg("M", bytes([2]) + b"v1 error text")]

os.makedirs("corpus", exist_ok=True)
def write(name, ctrl, frames):
    with open(os.path.join("corpus", name), "wb") as f:
        f.write(bytes([ctrl]) + b"".join(frames))

write("client_handshake_v2", 0x3f, client)
write("controller_handshake_v2", 0x3f, controller)
write("controller_handshake_split_1", 0x00, controller)
write("controller_handshake_split_7", 0x06, controller)
write("controller_v1", 0x40 | 0x3f, [pkg("V", b"\x00"), pkg("V", b"\x01"), pkg("O", ",".join(types).encode()),
                                      pkg("M", b"\x02protocol error")])
write("refusals", 0x10, refusals)
write("malformed_short_length", 0x3f, [controller[0], b"\x00\x02\x55"])
write("malformed_unknown_type", 0x3f, [b"\x00\x04\x42\x00"])
write("malformed_short_payload", 0x3f, [controller[2], b"\x00\x06\x55\x01\x00\x00"])
