"""Independent reader of skinbot MCAP logs, in either encoding.

The Python `mcap` package reads the file. A JSON message is parsed with `json`; a protobuf
message is decoded by Google's `protobuf` package from the FileDescriptorSet stored in the
file itself as the channel's schema. Either way the message, as a dict in Foxglove's JSON
conventions (times as {sec, nsec}, enums as numbers), is validated against the JSON schema of
its type: the one stored in the file (JSON logs) or the repository's copy
(crates/skinbot-log/schemas: Foxglove's published schemas and skinbot's own).

Usage: check_mcap.py LOG.mcap [--every N] [--same-as OTHER.mcap] [--mission]
                    [--inspection SUMMARY.json] [--pil]
  --every N       validate the first and every N-th message of the high-rate channels (all of the others)
  --mission       the log of a walk on a fuselage: /gait and /gait/phase too, and the walk's
                  geometry checked from the messages alone (the foot's clearance is its
                  distance to the fuselage's axis less R; /tf places the moving frame's foot
                  where /gait says; the fuselage is a CylinderPrimitive of radius R; /scene/path
                  sends each piece of the feet's paths once)
  --inspection S  an inspection's log (implies --mission): its /inspection/coverage grid,
                  decoded cell by cell from its fields, gives the coverage, the reachable
                  coverage, the overlap and the areas the run's summary S reports; the
                  /scene/coverage mesh lies on the skin and is sent in tiles, each again
                  only when it changed
  --pil           the log of `skinbot pil`: its /pil channel too
  --same-as OTHER every message of LOG equals the message of OTHER at the same place (the
                  same run written in the other encoding)
Exit code 0 when every message decodes and validates; prints 'N passed, N failed'.
"""
import base64
import json
import math
import os
import struct
import sys
from collections import Counter

import jsonschema
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.descriptor import FieldDescriptor
from mcap.reader import make_reader

EXPECTED = {
    "/robot/joint_state": "skinbot.JointState",
    "/robot/cartesian": "skinbot.Cartesian",
    "/controller": "skinbot.Controller",
    "/adhesion": "skinbot.Adhesion",
    "/tf": "foxglove.FrameTransforms",
    "/scene/static": "foxglove.SceneUpdate",
    "/scene": "foxglove.SceneUpdate",
    "/scene/path": "foxglove.SceneUpdate",
    "/joint_states": "foxglove.JointStates",
    "/robot_description": "skinbot.RobotDescription",
    "/events": "foxglove.Event",
    "/log": "foxglove.Log",
}
MISSION = {"/gait": "skinbot.Gait", "/gait/phase": "skinbot.PhaseEnd"}
INSPECTION = {"/scene/coverage": "foxglove.SceneUpdate", "/inspection/coverage": "foxglove.Grid"}
PIL = {"/pil": "skinbot.Pil"}
# foxglove.PackedElementField's numeric types: struct format
NUMERIC = {1: "B", 2: "b", 3: "H", 4: "h", 5: "I", 6: "i", 7: "f", 8: "d"}
# the channels that --every thins out to their first message and every N-th after it (every
# other one is validated whole) (and the scene updates: the path ones hold up to 2000 points,
# the coverage tiles whole meshes, the costliest to validate)
HIGH_RATE = {"/robot/joint_state", "/robot/cartesian", "/controller", "/adhesion", "/tf", "/joint_states", "/gait", "/pil",
             "/scene", "/scene/path", "/scene/coverage"}
SCHEMA_ENCODING = {"protobuf": "protobuf", "json": "jsonschema"}
SCHEMAS = os.path.join(os.path.dirname(__file__), "..", "..", "crates", "skinbot-log", "schemas")


def json_schema_file(name):
    """The repository's JSON schema of a message type."""
    package, short = name.split(".", 1)
    if package == "foxglove":
        path = os.path.join(SCHEMAS, "foxglove", f"{short}.json")
    else:
        path = os.path.join(SCHEMAS, f"{name}.json")
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def protobuf_class(schema):
    """The message class of a protobuf schema, built from its FileDescriptorSet alone."""
    fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    pending = list(fds.file)
    while pending:  # add each file after the files it imports
        added = False
        for f in list(pending):
            try:
                pool.Add(f)
            except TypeError:
                continue
            pending.remove(f)
            added = True
        if not added:
            raise ValueError(f"schema {schema.name}: unresolvable imports")
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))


def _fields(descriptor, cache={}):
    """A message type's fields as (name, has presence, converter or None, repeated), worked
    out once a type."""
    fields = cache.get(descriptor.full_name)
    if fields is None:
        fields = []
        for f in descriptor.fields:
            if f.type == FieldDescriptor.TYPE_MESSAGE:
                conv = as_dict
            elif f.type == FieldDescriptor.TYPE_BYTES:
                conv = lambda b: base64.b64encode(b).decode()
            else:
                conv = None
            is_repeated = getattr(f, "is_repeated", None)
            repeated = is_repeated if is_repeated is not None else f.label == FieldDescriptor.LABEL_REPEATED
            fields.append((f.name, f.has_presence, conv, repeated))
        cache[descriptor.full_name] = fields
    return fields


def as_dict(msg):
    """A protobuf message in Foxglove's JSON conventions: every field present but the unset
    optional ones (proto3 `optional`, and messages)."""
    name = msg.DESCRIPTOR.full_name
    if name in ("google.protobuf.Timestamp", "google.protobuf.Duration"):
        return {"sec": msg.seconds, "nsec": msg.nanos}
    out = {}
    for fname, presence, conv, repeated in _fields(msg.DESCRIPTOR):
        if presence and not msg.HasField(fname):
            continue  # an unset optional field, left out as in Foxglove's JSON
        v = getattr(msg, fname)
        if conv is None:
            out[fname] = list(v) if repeated else v
        else:
            out[fname] = [conv(x) for x in v] if repeated else conv(v)
    return out


class Walk:
    """The geometry of a walk's log, checked from its messages."""

    TOPICS = {"/gait", "/tf", "/scene/static", "/gait/phase", "/scene/path"}

    def __init__(self):
        self.radius = float("nan")
        self.gait = {}  # log time -> (mover, foot)
        self.phases = []
        self.cylinder = None
        self.tf_checked = 0
        self.gait_seen = 0
        self.path_ids = Counter()
        self.landed = 0

    def see(self, topic, t, m):
        if topic == "/gait":
            foot = m["foot"]
            # f32 in the log: the clearance and the foot agree to a few f32 ulps of R
            clearance = math.hypot(foot["y"], foot["z"]) - self.radius
            if abs(clearance - m["clearance"]) > 2e-6 * self.radius:
                yield f"clearance {m['clearance']} but the foot is {clearance} m off the skin"
            if m["inner_attached"] == m["outer_attached"]:
                yield "exactly one frame must hold"
            if (m["mover"] == "inner") != m["outer_attached"]:
                yield f"mover {m['mover']} but inner_attached = {m['inner_attached']}"
            self.gait[t] = (m["mover"], foot)
            self.gait_seen += 1
        elif topic == "/tf":
            g = self.gait.get(t)
            for tr in m["transforms"]:
                if g is not None and tr["parent_frame_id"] == "fuselage" and tr["child_frame_id"] == g[0]:
                    at = tr["translation"]
                    d = math.dist([at["x"], at["y"], at["z"]], [g[1][k] for k in "xyz"])
                    if d > 1e-5:
                        yield f"/tf puts the {g[0]} foot {d} m from where /gait says"
                    self.tf_checked += 1
        elif topic == "/scene/static":
            for e in m["entities"]:
                if e["id"] == "fuselage" and e.get("cylinders"):
                    self.cylinder = e["cylinders"][0]["size"]
        elif topic == "/gait/phase":
            self.phases.append(m)
        elif topic == "/scene/path":
            # incremental: each piece of the paths, and each batch of footholds, sent once
            for e in m["entities"]:
                self.path_ids[e["id"]] += 1
                if e["id"].startswith("footholds_landed/"):
                    self.landed += len(e.get("spheres", []))

    def finish(self):
        if self.cylinder is None:
            yield "no fuselage CylinderPrimitive on /scene/static"
        elif abs(self.cylinder["x"] - 2 * self.radius) > 1e-9 or abs(self.cylinder["y"] - 2 * self.radius) > 1e-9:
            yield f"the fuselage cylinder is {self.cylinder}, not of radius {self.radius}"
        if self.tf_checked == 0 or self.gait_seen == 0:
            yield "no /tf of the moving foot to check against /gait"
        for i, p in enumerate(self.phases):
            if p["phase"] != i:
                yield f"phase {p['phase']} at position {i}"
        movers = [p["mover"] for p in self.phases]
        if any(a == b for a, b in zip(movers, movers[1:])):
            yield "the frames do not alternate"
        resent = [i for i, n in self.path_ids.items() if n > 1]
        if resent:
            yield f"/scene/path sends {resent[0]} {self.path_ids[resent[0]]} times"
        if not self.path_ids:
            yield "/scene/path sends nothing"
        done = sum(1 for p in self.phases if p["completed"])
        if self.landed != done:
            yield f"/scene/path shows {self.landed} footholds landed, /gait/phase {done} completed phases"
        print(f"walk: {len(self.phases)} phases, {self.gait_seen} /gait samples, {self.tf_checked} feet in /tf checked, "
              f"{len(self.path_ids)} path pieces")


class Inspection:
    """An inspection's coverage in its log, against the run's summary."""

    TOPICS = {"/inspection/coverage", "/scene/coverage"}

    def __init__(self, summary):
        with open(summary) as f:
            self.summary = json.load(f)
        self.grid = None
        self.tiles = {}  # id -> its latest entity
        self.tile_sends = Counter()
        self.radius = float("nan")

    def see(self, topic, t, m):
        if topic == "/inspection/coverage":
            if self.grid is not None:
                yield "a second /inspection/coverage"
            self.grid = m
        elif topic == "/scene/coverage":
            for e in m["entities"]:
                previous = self.tiles.get(e["id"])
                if previous is not None and previous["triangles"][0]["colors"] == e["triangles"][0]["colors"]:
                    yield f"tile {e['id']} resent unchanged"
                self.tiles[e["id"]] = e
                self.tile_sends[e["id"]] += 1

    def finish(self):
        g = self.grid
        if g is None:
            yield "no /inspection/coverage"
            return
        data = g["data"]
        data = base64.b64decode(data) if isinstance(data, str) else data
        fields = {f["name"]: (f["offset"], NUMERIC[f["type"]]) for f in g["fields"]}
        # the 3D panel's "RGBA (separate fields)" colour mode needs all four, as UINT8
        for name in ("red", "green", "blue", "alpha"):
            if fields.get(name, (0, ""))[1] != "B":
                yield f"the grid has no UINT8 field {name}"
        nx, stride, row = g["column_count"], g["cell_stride"], g["row_stride"]
        if row != nx * stride or len(data) % row:
            yield f"grid of {len(data)} bytes, rows of {row}, {nx} columns of {stride}"
            return
        ny = len(data) // row

        def value(name, x, y):
            off, fmt = fields[name]
            return struct.unpack_from("<" + fmt, data, y * row + x * stride + off)[0]

        # kinds: 0 kept out, 1 unreachable, 2 owed, 3 reachable
        kinds = Counter()
        covered = covered_reachable = multi = 0
        for y in range(ny):
            for x in range(nx):
                k = value("kind", x, y)
                kinds[k] += 1
                if k == 0 or value("passes", x, y) == 0:
                    continue
                covered += 1
                covered_reachable += k == 3
                multi += value("overlap", x, y)
        area = g["cell_size"]["x"] * g["cell_size"]["y"]
        target = kinds[1] + kinds[2] + kinds[3]
        s = self.summary
        mine = {
            "coverage": covered / target,
            "reachable_coverage": covered_reachable / kinds[3] if kinds[3] else 0.0,
            "overlap": multi / covered if covered else 0.0,
            "target_area_m2": target * area,
            "covered_area_m2": covered * area,
            "unreachable_area_m2": kinds[1] * area,
            "owed_area_m2": kinds[2] * area,
            "keep_out_area_m2": kinds[0] * area,
        }
        for key, v in mine.items():
            if abs(v - s[key]) > 1e-9 * max(1.0, abs(v)):
                yield f"{key}: the grid gives {v}, the summary {s[key]}"
        # the mesh: every vertex 3 mm above the skin, and tiles sent again only when changed
        r = self.radius + 3e-3
        worst = 0.0
        for e in self.tiles.values():
            for tri in e["triangles"]:
                for p in tri["points"]:
                    worst = max(worst, abs(math.hypot(p["y"], p["z"]) - r))
        if not self.tiles or worst > 1e-9:
            yield f"{len(self.tiles)} tiles, a vertex {worst} m off the skin"
        print(f"inspection: {nx} x {ny} cells, coverage {mine['coverage']:.4f}, {len(self.tiles)} tiles sent "
              f"{sum(self.tile_sends.values())} times")


def main() -> int:
    path = sys.argv[1]
    every = int(sys.argv[sys.argv.index("--every") + 1]) if "--every" in sys.argv else 1
    other = sys.argv[sys.argv.index("--same-as") + 1] if "--same-as" in sys.argv else None
    inspection = Inspection(sys.argv[sys.argv.index("--inspection") + 1]) if "--inspection" in sys.argv else None
    mission = "--mission" in sys.argv or inspection is not None
    expected = dict(EXPECTED, **MISSION) if mission else EXPECTED
    if inspection is not None:
        expected.update(INSPECTION)
    if "--pil" in sys.argv:
        expected = dict(expected, **PIL)
    walk = Walk() if mission else None
    failed = 0
    passed = 0
    counts = Counter()
    decoders = {}
    validators = {}
    last_time = {}
    decoded = []
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None or not summary.chunk_indexes:
            print(f"{path}: no summary or chunk index (Foxglove could not seek)")
            return 1
        encodings = {c.message_encoding for c in summary.channels.values()}
        if len(encodings) != 1 or not encodings <= set(SCHEMA_ENCODING):
            print(f"{path}: message encodings {encodings}: one of protobuf, json expected")
            return 1
        encoding = encodings.pop()
        topics = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        if mission:
            meta = {k: v for m in reader.iter_metadata() if m.name == "skinbot" for k, v in m.metadata.items()}
            if meta.get("mission") != "true":
                print(f"{path}: the metadata does not say mission = true")
                failed += 1
            walk.radius = float(meta.get("fuselage_radius_m", "nan"))
            if inspection is not None:
                inspection.radius = walk.radius
        for topic, name in expected.items():
            schema = topics.get(topic)
            if schema is None or schema.name != name or schema.encoding != SCHEMA_ENCODING[encoding]:
                print(f"{path}: channel {topic} missing or with the wrong schema: {schema}")
                failed += 1
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            counts[channel.topic] += 1
            prev = last_time.get(channel.topic, -1)
            if message.log_time < prev or message.publish_time != message.log_time:
                print(f"{channel.topic}: time not monotonic at sequence {message.sequence}")
                failed += 1
            last_time[channel.topic] = message.log_time
            thinned = (counts[channel.topic] - 1) % every and channel.topic in HIGH_RATE
            watchers = [w for w in (walk, inspection) if w is not None and channel.topic in w.TOPICS]
            if encoding == "json":
                data = json.loads(message.data)
                ts = data.get("timestamp")
                stamp = None if ts is None else ts["sec"] * 1_000_000_000 + ts["nsec"]
            else:
                cls = decoders.get(schema.id)
                if cls is None:
                    cls = decoders[schema.id] = protobuf_class(schema)
                msg = cls.FromString(message.data)
                # a message as a dict only where it is looked at (the conversion is the
                # reader's own cost): compared, watched or validated
                data = as_dict(msg) if other is not None or watchers or not thinned else None
                stamp = None
                if "timestamp" in cls.DESCRIPTOR.fields_by_name and msg.HasField("timestamp"):
                    stamp = msg.timestamp.seconds * 1_000_000_000 + msg.timestamp.nanos
            if stamp is not None and stamp != message.log_time:
                print(f"{channel.topic} seq {message.sequence}: timestamp is not the log time")
                failed += 1
            if other is not None:
                decoded.append((channel.topic, message.log_time, data))
            for watcher in watchers:
                for problem in watcher.see(channel.topic, message.log_time, data):
                    print(f"{channel.topic} at {message.log_time} ns: {problem}")
                    failed += 1
            if thinned:
                continue
            v = validators.get(schema.id)
            if v is None:
                doc = json.loads(schema.data) if encoding == "json" else json_schema_file(schema.name)
                v = validators[schema.id] = jsonschema.validators.validator_for(doc)(doc)
            errors = list(v.iter_errors(data))
            if errors:
                failed += 1
                print(f"{channel.topic} seq {message.sequence}: {errors[0].message}")
            else:
                passed += 1
        stats = summary.statistics
        if stats is not None and stats.message_count != sum(counts.values()):
            print(f"statistics say {stats.message_count} messages, read {sum(counts.values())}")
            failed += 1
        names = [m.name for m in reader.iter_metadata()]
        if "skinbot" not in names:
            print("no skinbot metadata record")
            failed += 1
        if not any(a.name.endswith(".toml") for a in reader.iter_attachments()):
            print("no scenario attachment")
            failed += 1
    for name, watcher in (("walk", walk), ("inspection", inspection)):
        if watcher is None:
            continue
        for problem in watcher.finish():
            print(f"{name}: {problem}")
            failed += 1
    if other is not None:
        failed += compare(decoded, other)
    print(f"{encoding} log; messages per topic: " + ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


def compare(decoded, other):
    """Messages of `other` (a JSON log) equal to the decoded ones, in order; returns failures."""
    schemas = dict(EXPECTED, **MISSION, **INSPECTION, **PIL)
    # skinbot's own values are f32 (most of them); Foxglove's (/tf, the scenes, ...) are f64,
    # exact. A first reading takes a skinbot message's JSON numbers to the nearest f32, so that
    # a plain == (in C) settles the equal messages whose numbers are all f32; any other is read
    # again as it is and decided by `equal`
    def f32_of_text(text):
        return f32(float(text))

    def quick(topic, data):
        f32s = schemas.get(topic, "").startswith("skinbot.")
        return json.loads(data, parse_float=f32_of_text if f32s else float)

    with open(other, "rb") as f:
        theirs = [
            (c.topic, m.log_time, m.data)
            for _, c, m in make_reader(f).iter_messages(log_time_order=False)
        ]
    if len(theirs) != len(decoded):
        print(f"{other}: {len(theirs)} messages, {len(decoded)} in the log")
        return 1
    for mine, (topic, t, data) in zip(decoded, theirs):
        if mine == (topic, t, quick(topic, data)):
            continue
        them = (topic, t, json.loads(data))
        if not equal(mine, them, f32_values=schemas[mine[0]].startswith("skinbot.")):
            print(f"differs from {other} at {mine[0]} t = {mine[1]} ns:\n  {mine[2]}\n  {them[2]}")
            return 1
    print(f"all {len(decoded)} messages equal those of {other}")
    return 0


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def equal(a, b, f32_values):
    """Equal values. With `f32_values`, a protobuf float (an f32, exact
    in Python) equals the JSON text of the same f32 (its shortest decimal), which Python parses
    to the nearest f64; otherwise (f64 fields) they must be the same number."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(equal(a[k], b[k], f32_values) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(equal(x, y, f32_values) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, (int, float)):
        if f32_values and a != b:
            return f32(a) == a and f32(b) == a
        # (== takes −0.0 for +0.0: prost writes no −0.0, which reads back as +0.0)
        return a == b
    return a == b


if __name__ == "__main__":
    sys.exit(main())
