"""A standing fuzz test of URDF input: hypothesis mutations of tests/data/urdf/*.urdf through a real process.

The mutations are text-level: hostile snippets spliced in (xacro markup in and out of
comments, character references XML forbids, DTDs, CDATA, emoji, huge and non-finite
numbers, a mimic of nobody, a floating joint, an unknown encoding), spans deleted or
repeated, numbers replaced by extreme ones, names replaced by Unicode, keywords and output-like
names, the XML declaration's encoding replaced. One subprocess runs ``validate`` and
``convert --dh standard`` on every mutated file through ``robotspec.cli.main``, its
stdout an ASCII stream as under PYTHONIOENCODING=ascii; the property: exit 0 or 2, no
traceback, every line of a refusal located (FILE:LINE:COL) or a ``robotspec: error``, and
no hang (the subprocess's timeout). Derandomized and bounded: two examples of five
files each, a few seconds.
"""

from __future__ import annotations

import json
import os
import random
import re
import subprocess
import sys
import tempfile

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT
from urdf_support import URDFS

SEEDS = {name: (URDFS / name).read_text(encoding="utf-8")
         for name in ("double_pendulum.urdf", "double_pendulum_continuous.urdf", "ur5.urdf")}
SNIPPETS = [
    "<!-- ${x} <xacro:if value='1'/> $(find pkg) -->", '<xacro:macro name="m"/>', "${l}", "$(arg a)", "&#1;",
    "&#xFFFE;", "&amp;", "\U0001f916", "\u5173\u8282", "\u202e", '<axis xyz="1e308 1e308 0"/>',
    '<origin xyz="1 2" rpy="1e20 1e15 nan"/>', '<mimic joint="nobody" multiplier="1e60"/>', "<?pi data?>",
    "<!DOCTYPE r [<!ENTITY a 'b'>]>", "<![CDATA[ ${x} ]]>", '<limit lower="1" upper="-1"/>', '<mass value="-1"/>',
    '<joint name="f" type="floating"><parent link="world"/><child link="x"/></joint>', "</joint>", "<", '"', "\x00",
    '<inertial><mass value="1"/><mass value="2"/></inertial>', '<?xml version="1.0" encoding="x-nope-42"?>',
    "<link name='a'/>", "<g>" * 80,
]
ENCODINGS = ["x-nope-42", "shift_jis", "utf-16", "latin-1", "ascii", "utf-8"]
NAMES = ["\U0001f916", "\u673a\u5668\u4eba\U0001f916", "lambda", "None", "_x", "-x", "c1", "q1_dot", "\u00e9",
         "\u5173\u82821", "a\u202eb", "g", "sin", "base_link"]
NUMBERS = ["1e400", "-1e308", "1e51", "nan", "inf", "-0", "1e-320", "0x10", "1_000", "3.14159265358979e15"]
TIMEOUT = 120
FILES = 5
DRIVER = r"""
import io, json, sys, traceback
from robotspec.cli import main
results = []
for path in sys.argv[2:]:
    for command in (["validate", path], ["convert", path, "--dh", "standard", "-o", sys.argv[1] + "/out.yaml"]):
        out, err = io.BytesIO(), io.StringIO()
        stdout, stderr = sys.stdout, sys.stderr
        sys.stdout, sys.stderr = io.TextIOWrapper(out, encoding="ascii"), err
        try:
            main(command)
            status = 0
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        except BaseException:
            status = "crash"
            err.write(traceback.format_exc())
        finally:
            sys.stdout.flush()
            sys.stdout, sys.stderr = stdout, stderr
        results.append({"path": path, "command": command[0], "status": status, "stderr": err.getvalue()})
print(json.dumps(results))
"""


def mutated_urdf(rng: random.Random) -> str:
    """A test URDF with 1-4 text mutations: a snippet spliced in, a span deleted or repeated, a number, a
    name or the XML declaration's encoding replaced."""
    text = SEEDS[rng.choice(sorted(SEEDS))]
    for _ in range(rng.randint(1, 4)):
        kind = rng.choice(["splice", "delete", "repeat", "number", "name", "prolog"])
        at = rng.randint(0, len(text))
        if kind == "splice":
            text = text[:at] + rng.choice(SNIPPETS) + text[at:]
        elif kind == "delete":
            text = text[:at] + text[at + rng.randint(1, 200):]
        elif kind == "repeat":
            span = text[at:at + rng.randint(1, 400)]
            text = text[:at] + span + span + text[at:]
        elif kind == "name":
            names = list(re.finditer(r'(?:name|link|joint)="([^"]*)"', text))
            if names:
                match = rng.choice(names)
                text = text[:match.start(1)] + rng.choice(NAMES) + text[match.end(1):]
        elif kind == "prolog":
            body = re.sub(r"^<\?xml[^>]*\?>", "", text)
            text = f'<?xml version="1.0" encoding="{rng.choice(ENCODINGS)}"?>' + body
        else:
            numbers = list(re.finditer(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", text))
            if numbers:
                match = rng.choice(numbers)
                text = text[:match.start()] + rng.choice(NUMBERS) + text[match.end():]
    return text


@settings(max_examples=2, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_mutated_urdfs_exit_0_or_2_with_located_messages(seed):
    """Each example: FILES mutated URDFs drawn from the seed hypothesis gives (a random.Random, so that one
    example holds many kinds of mutation), all run in one subprocess."""
    rng = random.Random(seed)
    texts = [mutated_urdf(rng) for _ in range(FILES)]
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for k, text in enumerate(texts):
            path = os.path.join(tmp, f"fuzz{k}.urdf")
            with open(path, "w", encoding="utf-8", errors="surrogatepass") as handle:
                handle.write(text)
            paths.append(path)
        env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        done = subprocess.run([sys.executable, "-c", DRIVER, tmp, *paths], cwd=tmp, env=env, capture_output=True,
                              text=True, timeout=TIMEOUT)
        assert done.returncode == 0, done.stderr[-3000:]
        for result in json.loads(done.stdout.splitlines()[-1]):
            what = f"robotspec {result['command']} {result['path']}:\n{result['stderr'][-3000:]}"
            assert result["status"] in (0, 2) and "Traceback" not in result["stderr"], what
            if result["status"] == 2:
                for line in result["stderr"].strip().splitlines():
                    assert re.match(re.escape(result["path"]) + r":\d+:\d+: ", line) or "warning:" in line \
                        or line.startswith(("robotspec: error: ", "robotspec: note: ")), what
