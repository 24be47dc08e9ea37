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

# The primary client interface (primary_corpus/): version message, robot state messages with an opaque
# sub-package and KINEMATICS_INFO (6 uint32 checksums, 4 x 6 doubles, uint32 status), split every way.
def ppkg(t, payload=b""):
    return struct.pack(">iB", len(payload) + 5, t) + payload

def kin(checksums=(1, 2, 3, 4, 5, 6)):
    theta = [0.0] * 6
    a = [0, -0.24355, -0.2132, 0, 0, 0]
    d = [0.15185, 0, 0, 0.13105, 0.08535, 0.0921]
    alpha = [1.5707963267948966, 0, 0, 1.5707963267948966, -1.5707963267948966, 0]
    body = struct.pack(">6I", *checksums) + struct.pack(">6d", *theta) + struct.pack(">6d", *a)
    body += struct.pack(">6d", *d) + struct.pack(">6d", *alpha) + struct.pack(">I", 0)
    return ppkg(5, body)

version = ppkg(20, struct.pack(">QbbB", 0, -1, 3, 9) + b"URControl" + struct.pack(">BBii", 5, 11, 6, 1000) + b"01-01-2024")
state_msg = ppkg(16, ppkg(0, bytes(46)) + kin())
os.makedirs("primary_corpus", exist_ok=True)
def pwrite(name, ctrl, frames):
    with open(os.path.join("primary_corpus", name), "wb") as f:
        f.write(bytes([ctrl]) + b"".join(frames))
pwrite("version_and_state", 0x3f, [version, state_msg, state_msg])
pwrite("state_split_1", 0x00, [version, state_msg])
pwrite("state_split_5", 0x04, [state_msg])
pwrite("kinematics_short", 0x3f, [ppkg(16, ppkg(5, bytes(219)))])
pwrite("subpackage_overrun", 0x3f, [ppkg(16, struct.pack(">iB", 400, 5) + bytes(20))])
pwrite("size_below_header", 0x3f, [struct.pack(">iB", 3, 16)])
