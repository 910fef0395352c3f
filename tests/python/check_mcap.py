"""Independent reader of skinbot MCAP logs: the Python `mcap` package decodes every message,
and each JSON message is validated against the JSON schema stored in the file itself.

Usage: check_mcap.py LOG.mcap [--every N]   (validate every N-th message of each channel)
Exit code 0 when every message decodes and validates; prints 'N passed, N failed'.
"""
import json
import sys
from collections import Counter

import jsonschema
from mcap.reader import make_reader

EXPECTED = {
    "/robot/joint_state": "skinbot.JointState",
    "/robot/cartesian": "skinbot.Cartesian",
    "/controller": "skinbot.Controller",
    "/tf": "foxglove.FrameTransforms",
    "/scene": "foxglove.SceneUpdate",
    "/log": "foxglove.Log",
}


def main() -> int:
    path = sys.argv[1]
    every = int(sys.argv[sys.argv.index("--every") + 1]) if "--every" in sys.argv else 1
    failed = 0
    passed = 0
    counts = Counter()
    validators = {}
    last_time = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None or not summary.chunk_indexes:
            print(f"{path}: no summary or chunk index (Foxglove could not seek)")
            return 1
        topics = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        for topic, name in EXPECTED.items():
            schema = topics.get(topic)
            if schema is None or schema.name != name or schema.encoding != "jsonschema":
                print(f"{path}: channel {topic} missing or with the wrong schema: {schema}")
                failed += 1
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            counts[channel.topic] += 1
            if channel.message_encoding != "json":
                print(f"{channel.topic}: encoding {channel.message_encoding}")
                failed += 1
                continue
            prev = last_time.get(channel.topic, -1)
            if message.log_time < prev or message.publish_time != message.log_time:
                print(f"{channel.topic}: time not monotonic at sequence {message.sequence}")
                failed += 1
            last_time[channel.topic] = message.log_time
            data = json.loads(message.data)
            if counts[channel.topic] % every and channel.topic not in ("/log", "/scene"):
                continue
            v = validators.get(schema.id)
            if v is None:
                doc = json.loads(schema.data)
                v = jsonschema.validators.validator_for(doc)(doc)
                validators[schema.id] = v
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
    print("messages per topic: " + ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
