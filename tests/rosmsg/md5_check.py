#!/usr/bin/env python3
"""Check the ROS1 message types defined in rosmsg/ against their original .msg files.

For every non-Debian message type livgo writes into bags (Livox CustomMsg, gnss_comm), this
script holds the original .msg text (copied byte for byte from the upstream repositories, see
SOURCES) and

  1. computes the md5sum with its own implementation of the genmsg algorithm (comments and
     whitespace stripped, constants first, nested types replaced by their md5, package names
     dropped) and, when Debian's python3-genmsg is importable, with genmsg itself;
  2. compares it with the md5sum published for the type (PUBLISHED_MD5: values that appear in
     bags, rosbag info listings and gencpp/genlisp/genjs outputs of other workspaces);
  3. computes the full definition text that rosbag stores ("MSG: pkg/Type" sections separated
     by 80 '=' characters, genmsg.compute_full_text) as gencpp writes it into C++ headers
     (one "line\\n" literal per line);
  4. reads rosmsg/<pkg>/<Type>.h and checks its MD5Sum, DataType and Definition traits.

Usage: md5_check.py [ROSMSG_DIR]   (default: the rosmsg/ folder next to tests/)
Exit code 0 when everything matches, 1 otherwise. Importable: the bag tests and tools reuse
MESSAGES, md5sum() and full_text().
"""

import hashlib
import os
import re
import sys

# std_msgs/Header as Debian's ros-std-msgs ships it (noetic). Used when the python3-std-msgs
# module is absent; when present, the two must agree.
HEADER_TEXT = (
    "# Standard metadata for higher-level stamped data types.\n"
    "# This is generally used to communicate timestamped data \n"
    "# in a particular coordinate frame.\n"
    "# \n"
    "# sequence ID: consecutively increasing ID \n"
    "uint32 seq\n"
    "#Two-integer timestamp that is expressed as:\n"
    "# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called 'secs')\n"
    "# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called 'nsecs')\n"
    "# time-handling sugar is provided by the client library\n"
    "time stamp\n"
    "#Frame this data is associated with\n"
    "string frame_id\n")

# The CustomPoint.msg of livox_ros_driver (v1, master) and livox_ros_driver2 are the same text.
_LIVOX_POINT = (
    "# Livox costom pointcloud format.\n"
    "\n"
    "uint32 offset_time      # offset time relative to the base time\n"
    "float32 x               # X axis, unit:m\n"
    "float32 y               # Y axis, unit:m\n"
    "float32 z               # Z axis, unit:m\n"
    "uint8 reflectivity      # reflectivity, 0~255\n"
    "uint8 tag               # livox tag\n"
    "uint8 line              # laser number in lidar\n"
    "\n")

# Original .msg texts, dependencies first. The file text is what genmsg puts into the stored
# definition (comments and trailing newlines included).
MESSAGES = [
    ("std_msgs/Header", HEADER_TEXT),
    ("livox_ros_driver/CustomPoint", _LIVOX_POINT),
    ("livox_ros_driver/CustomMsg",
     "# Livox publish pointcloud msg format.\n"
     "\n"
     "Header header             # ROS standard message header\n"
     "uint64 timebase           # The time of first point\n"
     "uint32 point_num          # Total number of pointclouds\n"
     "uint8  lidar_id           # Lidar device id number\n"
     "uint8[3]  rsvd            # Reserved use\n"
     "CustomPoint[] points      # Pointcloud data\n"
     "\n"),
    ("livox_ros_driver2/CustomPoint", _LIVOX_POINT),
    ("livox_ros_driver2/CustomMsg",
     "# Livox publish pointcloud msg format.\n"
     "\n"
     "std_msgs/Header header    # ROS standard message header\n"
     "uint64 timebase           # The time of first point\n"
     "uint32 point_num          # Total number of pointclouds\n"
     "uint8  lidar_id           # Lidar device id number\n"
     "uint8[3]  rsvd            # Reserved use\n"
     "CustomPoint[] points      # Pointcloud data\n"
     "\n"),
    ("gnss_comm/GnssTimeMsg",
     "# This message contains GNSS time expressed in the form of \n"
     "# GNSS week number and time of week(in seconds)\n"
     "\n"
     "uint32 week\n"
     "float64 tow\n"),
    ("gnss_comm/GnssObsMsg",
     "# This message contains one-epoch measurements from one single satellite\n"
     "\n"
     "GnssTimeMsg time    # measurement time\n"
     "uint32 sat          # satellite ID (define by `sat_no` function in `gnss_utility.hpp`)\n"
     "float64[] freqs     # observed frequencies [Hz]\n"
     "float64[] CN0       # carrier-to-noise density ratio (signal strength) [dB-Hz]\n"
     "uint8[] LLI         # lost-lock indicator (1=lost)\n"
     "uint8[] code        # channel code\n"
     "float64[] psr       # pseudorange measurement [m]\n"
     "float64[] psr_std   # pseudorange standard deviation [m]\n"
     "float64[] cp        # carrier phase measurement [cycle]\n"
     "float64[] cp_std    # carrier phase standard deviation [cycle]\n"
     "float64[] dopp      # Doppler measurement [Hz]\n"
     "float64[] dopp_std  # Doppler standard deviation [Hz]\n"
     "# tracking status. bit_0:psr valid, bit_1:cp valid, \n"
     "# bit_2:half cp valid, bit_3:half cp subtracted\n"
     "uint8[]   status    "),
    ("gnss_comm/GnssMeasMsg",
     "# This message contains one-epoch measurements from multiple satellites\n"
     "\n"
     "GnssObsMsg[] meas"),
    ("gnss_comm/GnssEphemMsg",
     "# This message contains GPS, Galileo and BeiDou ephemeris data\n"
     "\n"
     "uint32 sat\n"
     "GnssTimeMsg ttr\n"
     "GnssTimeMsg toe\n"
     "GnssTimeMsg toc\n"
     "float64 toe_tow\n"
     "uint32 week\n"
     "uint32 iode\n"
     "uint32 iodc\n"
     "uint32 health\n"
     "uint32 code\n"
     "float64 ura\n"
     "float64 A\n"
     "float64 e\n"
     "float64 i0\n"
     "float64 omg\n"
     "float64 OMG0\n"
     "float64 M0\n"
     "float64 delta_n\n"
     "float64 OMG_dot\n"
     "float64 i_dot\n"
     "float64 cuc\n"
     "float64 cus\n"
     "float64 crc\n"
     "float64 crs\n"
     "float64 cic\n"
     "float64 cis\n"
     "float64 af0\n"
     "float64 af1\n"
     "float64 af2\n"
     "float64 tgd0\n"
     "float64 tgd1\n"
     "float64 A_dot\n"
     "float64 n_dot"),
    ("gnss_comm/GnssGloEphemMsg",
     "# This message contains GLONASS ephemeris data\n"
     "\n"
     "uint32 sat\n"
     "GnssTimeMsg ttr\n"
     "GnssTimeMsg toe\n"
     "int32  freqo\n"
     "uint32 iode\n"
     "uint32 health\n"
     "uint32 age\n"
     "float64 ura\n"
     "float64 pos_x\n"
     "float64 pos_y\n"
     "float64 pos_z\n"
     "float64 vel_x\n"
     "float64 vel_y\n"
     "float64 vel_z\n"
     "float64 acc_x\n"
     "float64 acc_y\n"
     "float64 acc_z\n"
     "float64 tau_n\n"
     "float64 gamma\n"
     "float64 delta_tau_n"),
    ("gnss_comm/StampedFloat64Array",
     "# A list of float values with timestamp\n"
     "\n"
     "Header header\n"
     "float64[] data"),
    ("gnss_comm/GnssPVTSolnMsg",
     "# This message contains information of UBX-NAV-PVT message. \n"
     "# reference: [1]. UBX-18010854-R08, page 132\n"
     "\n"
     "GnssTimeMsg time    # GNSS time of the navigation epoch\n"
     "# GNSS fix type (0=no fix, 1=dead reckoning only, 2=2D-fix, 3=3D-fix, \n"
     "# 4=GNSS+dead reckoning combined, 5=time only fix)\n"
     "uint8   fix_type\n"
     "bool    valid_fix   # if fix valid (1=valid fix)\n"
     "bool    diff_soln   # if differential correction were applied (1=applied)\n"
     "uint8   carr_soln   # carrier phase range solution status (0=no carrier phase, 1=float, 2=fix)\n"
     "uint8   num_sv      # number of satellites used in the solution\n"
     "float64 latitude    # latitude [degree]\n"
     "float64 longitude   # longitude [degree]\n"
     "float64 altitude    # height above ellipsoid [m]\n"
     "float64 height_msl  # height above mean sea level [m]\n"
     "float64 h_acc       # horizontal accuracy estimate [m]\n"
     "float64 v_acc       # vertical accuracy estimate [m]\n"
     "float64 p_dop       # Position DOP\n"
     "float64 vel_n       # NED north velocity [m/s]\n"
     "float64 vel_e       # NED east velocity [m/s]\n"
     "float64 vel_d       # NED down velocity [m/s]\n"
     "float64 vel_acc     # speed accuracy estimate [m/s]\n"),
    ("gnss_comm/GnssTimePulseInfoMsg",
     "# This message contains information of UBX-TIM-TP message. \n"
     "# reference: [1]. UBX-18010854-R08, page 156\n"
     "\n"
     "GnssTimeMsg time    # GNSS time of the next time pulse\n"
     "bool utc_based      # if the time is UTC (1=UTC, 0=GNSS)\n"
     "uint32 time_sys     # GNSS time reference system, if the time base is GNSS (utc_base=0)"),
]

SOURCES = {
    "livox_ros_driver": "github.com/Livox-SDK/livox_ros_driver livox_ros_driver/msg/*.msg (master: "
                        "the version with offset_time and tag that lddc.cpp fills)",
    "livox_ros_driver2": "github.com/Livox-SDK/livox_ros_driver2 msg/*.msg (master)",
    "gnss_comm": "github.com/HKUST-Aerial-Robotics/gnss_comm msg/*.msg (master, with comments)",
}

# md5sums published elsewhere for these types (not computed here).
PUBLISHED_MD5 = {
    "std_msgs/Header": "2176decaecbce78abc3b96ef049fabed",
    "livox_ros_driver/CustomMsg": "e4d6829bdfe657cb6c21a746c86b21a6",
    "livox_ros_driver/CustomPoint": "109a3cc548bb1f96626be89a5008bd6d",
    "livox_ros_driver2/CustomMsg": "e4d6829bdfe657cb6c21a746c86b21a6",
    "livox_ros_driver2/CustomPoint": "109a3cc548bb1f96626be89a5008bd6d",
    "gnss_comm/GnssTimeMsg": "bf90d33163be4f350369edc1830837b4",
    "gnss_comm/GnssObsMsg": "1989908f2a8a920a7a9e69d6804fb7e0",
    "gnss_comm/GnssMeasMsg": "0eafeb530a3e6637722c4e296734c119",
    "gnss_comm/GnssEphemMsg": "b4346f99e431c870e392a438684c0fe8",
    "gnss_comm/GnssGloEphemMsg": "6893dee0d8b1c9325a6693f3488e0144",
    "gnss_comm/StampedFloat64Array": "fb60495edd59d3fcf90e173153ae8a9a",
    "gnss_comm/GnssPVTSolnMsg": "d18171357d7a159f76d4d7c0b12fb631",
    "gnss_comm/GnssTimePulseInfoMsg": "de306035e295e3c4b1e0771a216b495a",
}

BUILTINS = {"bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32",
            "int64", "uint64", "float32", "float64", "string", "time", "duration"}

TEXTS = dict(MESSAGES)


def _strip_comment(line):
    return line.split("#", 1)[0].strip()


def resolve(type_name, package):
    """Package-qualified name of a field's base type (builtins unchanged)."""
    base = type_name.split("[", 1)[0]
    if base in BUILTINS:
        return base
    if base == "Header":
        return "std_msgs/Header"
    return base if "/" in base else package + "/" + base


def parse(full_name):
    """(constants, fields) of a message: [(type, name, value)], [(type, name)]."""
    constants, fields = [], []
    for line in TEXTS[full_name].split("\n"):
        clean = _strip_comment(line)
        if not clean:
            continue
        type_name, rest = clean.split(None, 1)
        if "=" in rest:
            name, value = rest.split("=", 1)
            constants.append((type_name, name.strip(), value.strip()))
        else:
            fields.append((type_name, rest.strip()))
    return constants, fields


def depends(full_name):
    """First-order dependencies in field order, as genmsg.load_msg_depends lists them."""
    package = full_name.split("/")[0]
    bases = [resolve(t, package) for t, _ in parse(full_name)[1]]
    return [base for base in bases if base not in BUILTINS]


def md5sum(full_name):
    """genmsg.compute_md5, reimplemented."""
    package = full_name.split("/")[0]
    constants, fields = parse(full_name)
    lines = ["%s %s=%s" % c for c in constants]
    for type_name, name in fields:
        base = resolve(type_name, package)
        if base in BUILTINS:
            lines.append("%s %s" % (type_name, name))
        else:
            lines.append("%s %s" % (md5sum(base), name))
    return hashlib.md5("\n".join(lines).strip().encode()).hexdigest()


def all_depends(full_name):
    out = []
    for dep in depends(full_name):
        out.append(dep)
        out.extend(all_depends(dep))
    unique = []
    for dep in out:
        if dep not in unique:
            unique.append(dep)
    return unique


def full_text(full_name):
    """genmsg.compute_full_text, reimplemented: the message_definition rosbag stores."""
    parts = [TEXTS[full_name] + "\n"]
    for dep in all_depends(full_name):
        parts.append("=" * 80 + "\n" + "MSG: %s\n" % dep + TEXTS[dep] + "\n")
    return "".join(parts)[:-1]


def gencpp_definition(full_name):
    """The Definition<> string gencpp compiles in: each line of the full text plus '\\n'."""
    lines = full_text(full_name).splitlines() or [""]
    return "".join(line + "\n" for line in lines)


def genmsg_values():
    """{name: (md5, full_text)} from Debian's genmsg, or None when it is not installed."""
    try:
        import genmsg
        import genmsg.gentools
        import genmsg.msg_loader
    except ImportError:
        return None
    context = genmsg.msg_loader.MsgContext.create_default()
    specs = {}
    for name, text in MESSAGES:
        specs[name] = genmsg.msg_loader.load_msg_from_string(context, text, name)
    for name, _ in MESSAGES:
        genmsg.msg_loader.load_msg_depends(context, specs[name], {})
    return {name: (genmsg.gentools.compute_md5(context, specs[name]),
                   genmsg.gentools.compute_full_text(context, specs[name]))
            for name, _ in MESSAGES}


def _unescape_c(literal):
    return re.sub(r'\\(.)', lambda m: {"n": "\n", "t": "\t"}.get(m.group(1), m.group(1)), literal)


def header_traits(path, full_name):
    """(md5, datatype, definition) as the C++ header at path declares them."""
    with open(path, encoding="utf-8") as f:
        source = f.read()
    package, short = full_name.split("/")
    prefix = (r"struct %s< ::%s::%s_<ContainerAllocator> >\s*\{"
              r"\s*static const char\* value\(\)\s*\{\s*return ")

    def trait(kind):
        match = re.search(prefix % (kind, package, short) + r"(.*?);\n", source, re.S)
        if not match:
            return None
        return "".join(_unescape_c(s) for s in re.findall(r'"((?:[^"\\]|\\.)*)"', match.group(1)))

    return trait("MD5Sum"), trait("DataType"), trait("Definition")


def main(argv):
    rosmsg_dir = argv[1] if len(argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "rosmsg")
    failures = []

    try:
        import std_msgs.msg
        if std_msgs.msg.Header._full_text != HEADER_TEXT:
            failures.append("std_msgs/Header: embedded text differs from Debian's std_msgs")
    except ImportError:
        print("note: python3-std-msgs not importable; using the embedded std_msgs/Header text")

    reference = genmsg_values()
    if reference is None:
        print("note: genmsg not importable; only the reimplemented algorithm is used")

    for name, _ in MESSAGES:
        md5 = md5sum(name)
        text = full_text(name)
        status = []
        if reference is not None:
            if reference[name][0] != md5:
                failures.append("%s: genmsg md5 %s != reimplemented %s"
                                % (name, reference[name][0], md5))
            if reference[name][1] != text:
                failures.append("%s: genmsg full text differs from the reimplemented one" % name)
            status.append("genmsg")
        if PUBLISHED_MD5.get(name) != md5:
            failures.append("%s: md5 %s != published %s" % (name, md5, PUBLISHED_MD5.get(name)))
        else:
            status.append("published")
        if not name.startswith("std_msgs/"):
            path = os.path.join(rosmsg_dir, name + ".h")
            if not os.path.exists(path):
                failures.append("%s: %s missing" % (name, path))
            else:
                h_md5, h_type, h_def = header_traits(path, name)
                if h_md5 != md5:
                    failures.append("%s: header MD5Sum %s != %s" % (name, h_md5, md5))
                if h_type != name:
                    failures.append("%s: header DataType %r" % (name, h_type))
                if h_def != gencpp_definition(name):
                    failures.append("%s: header Definition differs from the .msg full text" % name)
                status.append("header")
        print("%-32s %s  [%s]" % (name, md5, ", ".join(status)))

    for failure in failures:
        print("FAIL " + failure)
    print("OK" if not failures else "%d failure(s)" % len(failures))
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
