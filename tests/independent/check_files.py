"""Independent reader of the files somersault writes, using only public Python packages.

Usage: check_files.py [--allow-truncated] FILE...

- *.mcap / *.mcap.part: every message is read with the `mcap` package; JSON messages are
  validated against the JSON Schema stored in the file (`jsonschema`), protobuf messages are
  decoded with the schema stored in the file (`mcap-protobuf-support`), including the state
  frames (`somersault.HydraState`, `somersault.MicelleState`: every coordinate array as long as
  `x`, every number finite, zones 0..2); the postcard state frames of format 1 files are decoded
  by hand from their documented layout. A file without a summary is read linearly and
  must yield at least one message; with --allow-truncated a read error at the end is accepted.
- *.toml: parsed with tomllib and validated against schemas/<kind>-spec.schema.json.
- *.json: an analysis result, validated against schemas/analysis-result.schema.json.

Prints one JSON line per file and exits 1 if anything is invalid.
"""

import io
import json
import math
import struct
import sys
import tomllib
from pathlib import Path

import jsonschema
from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.reader import NonSeekingReader, make_reader
from mcap_protobuf.decoder import DecoderFactory

ROOT = Path(__file__).resolve().parents[2]
MAGIC = b"\x89MCAP0\r\n"


def varint(buf, pos):
    shift = value = 0
    while True:
        b = buf[pos]
        pos += 1
        value |= (b & 0x7F) << shift
        if not b & 0x80:
            return value, pos
        shift += 7


def decode_frame(data, zones):
    """postcard StateFrame { step: u64 varint, time: f64, x: Vec<[f64;3]>, v: Vec<[f64;3]> },
    followed by `zone: Vec<u8>` for a MicelleFrame (`zones`)."""
    step, pos = varint(data, 0)
    (time,) = struct.unpack_from("<d", data, pos)
    pos += 8
    counts = []
    for _ in range(2):
        n, pos = varint(data, pos)
        values = struct.unpack_from("<%dd" % (3 * n), data, pos)
        if not all(math.isfinite(v) for v in values):
            raise ValueError("non-finite value in state frame")
        pos += 24 * n
        counts.append(n)
    if zones:
        n, pos = varint(data, pos)
        if any(z > 2 for z in data[pos:pos + n]):
            raise ValueError("a zone is not 0, 1 or 2")
        pos += n
        counts.append(n)
    if pos != len(data):
        raise ValueError("state frame has %d trailing bytes" % (len(data) - pos))
    if len(set(counts)) != 1:
        raise ValueError("state frame arrays differ in length")
    return step, time, counts[0]


def check_state(name, decoded):
    """The protobuf state messages: one value per bead in every array, finite, zones 0..2."""
    n = len(decoded.x)
    arrays = [decoded.y, decoded.z, decoded.vx, decoded.vy, decoded.vz]
    if name == "somersault.MicelleState":
        if len(decoded.zone) != n or any(z > 2 for z in decoded.zone):
            return "zones are not one of 0, 1, 2 per monomer"
    if any(len(a) != n for a in arrays):
        return "state arrays differ in length"
    if not all(math.isfinite(v) for a in [decoded.x] + arrays for v in a):
        return "non-finite value in state frame"
    if n == 0:
        return "state frame without beads"
    return None


def decode_state(data):
    return decode_frame(data, zones=False)


def decode_micelle_state(data):
    return decode_frame(data, zones=True)


class JsonSchemaDecoders(McapDecoderFactory):
    """Decodes `json` messages and validates them against the channel's JSON Schema."""

    def __init__(self):
        self.validators = {}

    def decoder_for(self, message_encoding, schema):
        if message_encoding != "json":
            return None
        if schema is None or schema.encoding != "jsonschema":
            raise ValueError("json channel without a jsonschema")
        if schema.id not in self.validators:
            s = json.loads(schema.data)
            cls = jsonschema.validators.validator_for(s)
            cls.check_schema(s)
            self.validators[schema.id] = cls(s)
        validator = self.validators[schema.id]

        def decode(data):
            value = json.loads(data)
            validator.validate(value)
            return value

        return decode


class PostcardDecoders(McapDecoderFactory):
    """Decodes the `postcard` state frames of format 1 files from their documented layouts."""

    def decoder_for(self, message_encoding, schema):
        if message_encoding != "postcard":
            return None
        if schema is not None and schema.name == "somersault.MicelleFrame":
            return decode_micelle_state
        return decode_state


def check_mcap(path, allow_truncated):
    report = {"file": str(path), "messages": 0, "invalid": 0, "topics": {}, "truncated": False}
    problems = []
    with open(path, "rb") as f:
        data = f.read()
    factories = [DecoderFactory(), JsonSchemaDecoders(), PostcardDecoders()]
    finished = data.endswith(MAGIC)
    report["finished"] = finished
    if finished:
        reader = make_reader(io.BytesIO(data), decoder_factories=factories)
    else:
        # no summary to seek to: read the data section from the start, chunk by chunk
        reader = NonSeekingReader(io.BytesIO(data), decoder_factories=factories, validate_crcs=True)
    try:
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            report["messages"] += 1
            report["topics"][channel.topic] = report["topics"].get(channel.topic, 0) + 1
            if schema is not None and schema.name == "foxglove.PointCloud":
                names = [f.name for f in decoded.fields]
                if decoded.point_stride == 0 or len(decoded.data) % decoded.point_stride != 0 \
                        or not {"x", "y", "z"} <= set(names):
                    report["invalid"] += 1
                    problems.append("%s #%d: malformed point cloud" % (channel.topic, message.sequence))
            if schema is not None and schema.name in ("somersault.HydraState", "somersault.MicelleState"):
                problem = check_state(schema.name, decoded)
                if problem:
                    report["invalid"] += 1
                    problems.append("%s #%d: %s" % (channel.topic, message.sequence, problem))
            if schema is not None and schema.name == "foxglove.SceneUpdate" and channel.topic == "/hydra/scene":
                if not decoded.entities or not decoded.entities[0].spheres:
                    report["invalid"] += 1
                    problems.append("%s #%d: scene frame without beads" % (channel.topic, message.sequence))
    except (jsonschema.ValidationError, ValueError) as e:
        report["invalid"] += 1
        problems.append("invalid message %d: %s" % (report["messages"], str(e).splitlines()[0]))
    except Exception as e:  # noqa: BLE001 - a cut-off file ends with a read error
        report["truncated"] = True
        report["stopped"] = "%s: %s" % (type(e).__name__, e)
        if not allow_truncated:
            problems.append("read error: %s" % report["stopped"])
            report["invalid"] += 1
    if report["messages"] == 0:
        problems.append("no messages")
        report["invalid"] += 1
    report["problems"] = problems
    return report


def check_toml(path):
    report = {"file": str(path), "invalid": 0, "problems": []}
    with open(path, "rb") as f:
        spec = tomllib.load(f)
    schema_path = ROOT / "schemas" / ("%s-spec.schema.json" % spec.get("kind", "?"))
    schema = json.loads(schema_path.read_text())
    errors = list(jsonschema.validators.validator_for(schema)(schema).iter_errors(spec))
    report["invalid"] = len(errors)
    report["problems"] = [e.message for e in errors[:5]]
    return report


def check_result(path):
    report = {"file": str(path), "invalid": 0, "problems": []}
    value = json.loads(Path(path).read_text())
    schema = json.loads((ROOT / "schemas" / "analysis-result.schema.json").read_text())
    errors = list(jsonschema.validators.validator_for(schema)(schema).iter_errors(value))
    report["invalid"] = len(errors)
    report["problems"] = [e.message for e in errors[:5]]
    return report


def main(argv):
    allow = "--allow-truncated" in argv
    files = [a for a in argv if not a.startswith("--")]
    bad = 0
    for name in files:
        path = Path(name)
        if path.suffix == ".toml":
            r = check_toml(path)
        elif path.suffix == ".json":
            r = check_result(path)
        else:
            r = check_mcap(path, allow)
        bad += r["invalid"]
        print(json.dumps(r))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
