"""Generated code cannot be made to run or declare anything by the spec's strings.

Each hostile string below is put in a spec's `name`, in its link names and in the
spec's path (as directories and file name); the coordinate and the parameter get
non-ASCII identifiers (as far as the loader allows them). The NumPy and Python
modules are imported in a fresh interpreter inside an empty directory, the C
flavour is compiled with gcc -Wall -Werror; then:

- nothing ran: the directory holds no new file (the payloads `touch PWNED`);
- nothing was declared: the module's public names, the object's defined symbols
  (nm) and the header's macros (gcc -dM -E against an empty file) are exactly the
  expected ones, the symbols' prefix the name made a C identifier, typed here;
- the text is intact: the module docstring holds the spec's name as written.

And the functions still compute: fk of the planar arm against the textbook
x = l1 c1 + l2 c12, y = l1 s1 + l2 s12.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import sympy
from robotspec.compile.escape import c_comment, c_identifier, python_text
from robotspec.codegen.generate import code_model, render
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import load_spec

ROOT = Path(__file__).resolve().parent.parent
GCC = shutil.which("gcc")
NM = shutil.which("nm")
FUNCTIONS = ("fk", "jacobian", "M", "C", "g", "tau")

# (hostile text, the C prefix it must become)
HOSTILE = [
    ('x""";import os;os.system("touch PWNED");"""', "x_import_os_os_system_touch_PWNED"),
    ("x'''; import os; os.system('touch PWNED') #", "x_import_os_os_system_touch_PWNED"),
    ("*/ #define fk 1 /*", "define_fk_1"),
    ("*/\n#include </etc/passwd>\nint x; /*", "include_etc_passwd_int_x"),
    ("a */ int x; /* b", "a_int_x_b"),
    ("C:\\Users\\N\\x \\N{oops} \\u12 \\", "C_Users_N_x_N_oops_u12"),
    ('"\n__import__("os").system("touch PWNED")\n"', "import_os_system_touch_PWNED"),
    ("nul\x00here\r\x0b\x0c\x1b[31m", "nul_here_31m"),
    ("ℓ ü 漢字 \u2028 \u2029 \U0001F916 \ufeff", "robot"),
    ("??/\n#define M 0 ??= ??' ...", "define_M_0"),
    ("123 go", "robot_123_go"),
    ("int", "robot_int"),
]

SPEC = """robotspec: 1
name: {name}
convention: standard
coordinates: [q1, {coordinate}]
parameters: {{{parameter}: 0.7, l2: 0.5}}
links:
  - {{name: {link1}, joint: revolute, theta: q1, a: {parameter}, mass: 1.5, com: [-0.3, 0, 0], inertia: {{izz: 0.1}}}}
  - {{name: {link2}, joint: revolute, theta: {coordinate}, a: l2, mass: 1.0, com: [-0.2, 0, 0], inertia: {{izz: 0.05}}}}
"""


def write_spec(directory: Path, text: str, coordinate: str = "θ2", parameter: str = "λ1") -> Path:
    path = directory / "specs" / (text.replace("\x00", "0").replace("/", "/d/") + ".yaml")
    path.parent.mkdir(parents=True, exist_ok=True)
    quoted = {key: json.dumps(value, ensure_ascii=False) for key, value in
              (("name", text), ("link1", text + " 1"), ("link2", text + " 2"))}
    path.write_text(SPEC.format(coordinate=coordinate, parameter=parameter, **quoted), encoding="utf-8")
    return path


def load(directory: Path, text: str):
    """The hostile spec, with non-ASCII coordinate and parameter names if the loader takes them, else ASCII."""
    path = write_spec(directory, text)
    try:
        return load_spec(str(path))
    except SpecError:
        path.unlink()
        return load_spec(str(write_spec(directory, text, "q2", "l1")))


IMPORT = """
import json, sys
sys.path.insert(0, ".")
import generated_numpy, generated_python
print(json.dumps({m.__name__: {"names": sorted(n for n in dir(m) if not n.startswith("_")), "doc": m.__doc__,
                               "fk": [float(m.fk([0.3, -1.1], m.PARAMETER_DEFAULTS)[r][3]) for r in range(2)]}
                  for m in (generated_numpy, generated_python)}))
"""


def files_in(directory: Path) -> set:
    return {p.relative_to(directory) for p in directory.rglob("*")}


@pytest.mark.parametrize("text,prefix", HOSTILE, ids=[f"hostile{i}" for i in range(len(HOSTILE))])
def test_hostile_strings_neither_run_nor_declare(tmp_path, text, prefix):
    spec = load(tmp_path / "in", text)
    text = spec.name  # as YAML read it (it folds line separators in a quoted scalar)
    model = code_model(spec, FUNCTIONS, "argument")  # the parameters' names reach the code too
    work = tmp_path / "work"
    work.mkdir()
    (work / "generated_numpy.py").write_text(render(model, "numpy")["source"], encoding="utf-8")
    (work / "generated_python.py").write_text(render(model, "python")["source"], encoding="utf-8")
    c_files = render(model, "c", "robot.h")
    (work / "robot.h").write_text(c_files["header"], encoding="utf-8")
    (work / "robot.c").write_text(c_files["source"], encoding="utf-8")
    (work / "single.c").write_text(render(model, "c")["source"], encoding="utf-8")
    before = files_in(work)

    result = subprocess.run([sys.executable, "-B", "-c", IMPORT], cwd=work, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    modules = json.loads(result.stdout)
    for name, base in (("generated_numpy", "np"), ("generated_python", "math")):
        public = {base, "COORDINATES", "PARAMETERS", "PARAMETER_DEFAULTS", *FUNCTIONS}
        assert modules[name]["names"] == sorted(public), name
        assert modules[name]["doc"].startswith(text + ": fk, jacobian, M, C, g, tau, generated by robotspec")
        assert f"from {spec.path} (standard DH)" in modules[name]["doc"]
        x, y = modules[name]["fk"]
        assert math.isclose(x, 0.7 * math.cos(0.3) + 0.5 * math.cos(-0.8), abs_tol=1e-12)
        assert math.isclose(y, 0.7 * math.sin(0.3) + 0.5 * math.sin(-0.8), abs_tol=1e-12)

    if GCC is not None and NM is not None:
        for source in ("robot.c", "single.c"):
            obj = work / (source + ".o")
            compiled = subprocess.run([GCC, "-std=c99", "-Wall", "-Werror", "-c", "-o", str(obj), source],
                                      cwd=work, capture_output=True, text=True)
            assert compiled.returncode == 0, compiled.stderr
            defined = subprocess.run([NM, "--defined-only", "-g", "-j", str(obj)], capture_output=True, text=True)
            assert set(defined.stdout.split()) == {f"{prefix}_{f}" for f in FUNCTIONS}, source
            undefined = subprocess.run([NM, "--undefined-only", "-j", str(obj)], capture_output=True, text=True)
            assert set(undefined.stdout.split()) <= {"sin", "cos", "sqrt", "pow"}
            obj.unlink()
        for source in ("robot.h", "single.c"):
            assert header_macros(work / source) == {f"{prefix.upper()}_H", f"{prefix.upper()}_PARAMETERS"}
    assert files_in(work) == before, "the generated code created files"


def header_macros(path: Path) -> set[str]:
    """Macros a file defines beyond those of an empty file."""
    def macros(source):
        result = subprocess.run([GCC, "-std=c99", "-dM", "-E", str(source)], capture_output=True, text=True)
        assert result.returncode == 0, result.stderr
        return {line.split()[1].split("(")[0] for line in result.stdout.splitlines() if line.startswith("#define")}
    empty = path.parent / "empty.c"
    empty.write_text("#include <math.h>\n")
    try:
        return macros(path) - macros(empty)
    finally:
        empty.unlink()


def test_escapes_read_back_as_the_text():
    """python_text inside a docstring evaluates to the text itself; c_comment never closes or opens a comment."""
    for text, _ in HOSTILE:
        assert eval('"""' + python_text(text) + '"""') == text  # noqa: S307 (the point of the test)
        assert "\n" not in python_text(text) and "\x00" not in python_text(text)
        comment = c_comment(text)
        assert "*/" not in comment and "/*" not in comment and "??" not in comment and comment.isprintable()
    assert c_identifier("puma560") == "puma560" and c_identifier("puma560-symbolic") == "puma560_symbolic"


@pytest.mark.skipif(GCC is None, reason="no gcc")
def test_two_robots_link_into_one_program(tmp_path, cli):
    for spec in ("planar-2r", "planar-3r"):
        result = cli("codegen", ROOT / "specs" / f"{spec}.yaml", "--lang", "c", "--what", "tau", "--parameters",
                     "argument", "-o", tmp_path / f"{spec}.c")
        assert result.status == 0, result
    header = (tmp_path / "planar-2r.h").read_text()
    assert "#ifndef PLANAR_2R_H" in header and "void planar_2r_tau(" in header
    (tmp_path / "main.c").write_text(
        '#include "planar-2r.h"\n#include "planar-3r.h"\n#include <stdio.h>\n'
        "int main(void) {\n  double q[3] = {0.1, 0.2, 0.3}, z[3] = {0}, a[2], b[3];\n"
        "  double p2[PLANAR_2R_PARAMETERS] = {0}, p3[PLANAR_3R_PARAMETERS] = {0};\n"
        "  planar_2r_tau(q, z, z, p2, a);\n  planar_3r_tau(q, z, z, p3, b);\n"
        '  printf("%g %g\\n", a[0], b[0]);\n  return 0;\n}\n')
    built = subprocess.run([GCC, "-std=c99", "-Wall", "-Werror", "-o", "main", "main.c", "planar-2r.c", "planar-3r.c",
                            "-lm"], cwd=tmp_path, capture_output=True, text=True)
    assert built.returncode == 0, built.stderr


def test_prefix_option(cli):
    spec = ROOT / "specs" / "planar-2r.yaml"
    result = cli("codegen", spec, "--lang", "c", "--what", "g", "--prefix", "arm_1")
    assert result.status == 0, result
    assert "void arm_1_g(" in result.stdout and "#ifndef ARM_1_H" in result.stdout
    for bad in ("1arm", "arm-1", "int", "ärm", "a b", "", "x;int y"):
        result = cli("codegen", spec, "--lang", "c", "--prefix", bad)
        assert result.status == 2 and "not a C identifier" in result.stderr and not result.stdout, bad
    result = cli("codegen", spec, "--lang", "numpy", "--prefix", "arm")
    assert result.status == 2 and "applies to --lang c only" in result.stderr


def test_default_prefix_of_a_shipped_robot(cli):
    result = cli("codegen", ROOT / "specs" / "puma560.yaml", "--lang", "c", "--what", "tau")
    assert result.status == 0, result
    prototype = "void puma560_tau(const double q[6], const double qd[6], const double qdd[6], double out[6])"
    assert prototype in result.stdout
    assert "#ifndef PUMA560_H" in result.stdout


def test_header_name_that_cannot_be_included_is_refused(tmp_path, cli):
    target = tmp_path / 'a"b.c'
    result = cli("codegen", ROOT / "specs" / "planar-2r.yaml", "--lang", "c", "--what", "g", "-o", target)
    assert result.status == 2 and "cannot #include" in result.stderr
    assert not target.exists() and not (tmp_path / 'a"b.h').exists()


def test_further_functions_may_not_shadow_generated_ones():
    spec = load_spec(str(ROOT / "specs" / "planar-2r.yaml"))
    for name in ("C", "tau", "_arrays", "np", "def", "int", "a-b"):
        with pytest.raises(Exception, match="function name"):
            code_model(spec, ("g",), "argument", matrices={name: sympy.Matrix([[spec.coordinates[0]]])})


@pytest.mark.skipif(GCC is None or NM is None, reason="no gcc or nm")
def test_hostile_name_in_generated_inverse_kinematics(tmp_path, cli):
    """--what ik prints the name through the same escapes: the module imports, the C declares PREFIX_ik only."""
    text, prefix = HOSTILE[0]
    spec = write_spec(tmp_path / "in", text + " */ #define A 1 /* \\", coordinate="q2", parameter="l1")
    work = tmp_path / "work"
    work.mkdir()
    for lang, target in (("numpy", "generated_ik.py"), ("c", "ik.c")):
        result = cli("codegen", spec, "--what", "ik", "--lang", lang, "-o", work / target)
        assert result.status == 0, result
    before = files_in(work)
    script = "import sys; sys.path.insert(0, '.'); import generated_ik as m; print(m.__doc__.split(': closed')[0])"
    imported = subprocess.run([sys.executable, "-B", "-c", script], cwd=work, capture_output=True, text=True)
    assert imported.returncode == 0, imported.stderr
    assert imported.stdout.rstrip("\n") == text + " */ #define A 1 /* \\"
    compiled = subprocess.run([GCC, "-std=c99", "-Wall", "-Werror", "-c", "-o", "ik.o", "ik.c"], cwd=work,
                              capture_output=True, text=True)
    assert compiled.returncode == 0, compiled.stderr
    defined = subprocess.run([NM, "--defined-only", "-g", "-j", str(work / "ik.o")], capture_output=True, text=True)
    assert defined.stdout.split() == [f"{prefix}_define_A_1_ik"]
    (work / "ik.o").unlink()
    assert files_in(work) == before
