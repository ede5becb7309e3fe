"""``robotspec derive``: every derived result of a spec as stable files to commit.

Derivations use the spec's parameter values (symbols stay symbolic where the
value is null), so a changed number shows in the entries that depend on it.
For a spec ``arm.yaml`` it writes ``arm.<what>.json`` (for machines and for
``robotspec diff``) and ``arm.<what>.md`` (for review) for each derivation in
:data:`DERIVATIONS`. Each file starts with a header naming the spec, its
SHA-256 and the robotspec version; nothing else varies from run to run.
"""

from __future__ import annotations

import os
from collections.abc import Callable

from robotspec import __version__
from robotspec.ci.compare import DiffResult, diff_documents, read_document
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec
from robotspec.spec.output import write_files


def _fk(spec: RobotSpec) -> tuple[dict, str]:
    from robotspec.kinematics.forward import forward_kinematics
    from robotspec.render.common import fk_document, render_fk
    fk = forward_kinematics(spec, spec.parameter_values())
    return fk_document(fk), render_fk(fk, "markdown")


def _jacobian(spec: RobotSpec) -> tuple[dict, str]:
    from robotspec.singular.jacobian import point_jacobian
    from robotspec.render.singular import jacobian_document, render_jacobian
    result = point_jacobian(spec, "end_effector", spec.parameter_values())
    return jacobian_document(result), render_jacobian(result, "markdown")


def _singular(spec: RobotSpec) -> tuple[dict, str]:
    from robotspec.render.singular import render_singular, singular_document
    from robotspec.singular.analysis import singularities
    analysis = singularities(spec, numeric=True)
    return singular_document(analysis), render_singular(analysis, "markdown")


def _dynamics(spec: RobotSpec) -> tuple[dict, str]:
    from robotspec.dynamics.lagrange import equations_of_motion
    from robotspec.dynamics.checks import couplings
    from robotspec.render.dynamics import View, choose_fourier, dynamics_document, render_dynamics
    eom = equations_of_motion(spec, spec.parameter_values())
    view = View(couplings=couplings(eom), fourier=choose_fourier(eom))
    return dynamics_document(eom, view), render_dynamics(eom, "markdown", view)


DERIVATIONS: dict[str, Callable[[RobotSpec], tuple[dict, str]]] = {
    "fk": _fk,
    "jacobian": _jacobian,
    "singular": _singular,
    "dynamics": _dynamics,
}


def stem(spec: RobotSpec) -> str:
    """The spec file's name without its extension: the prefix of its derived files."""
    base = os.path.basename(spec.path)
    return base.rsplit(".", 1)[0] if "." in base else base


def header(spec: RobotSpec) -> dict:
    return {"spec": os.path.basename(spec.path), "sha256": spec.content_hash, "robotspec": __version__}


def derive(spec: RobotSpec) -> dict[str, dict | str]:
    """{file name: JSON document or Markdown text} of every derivation, in a fixed order."""
    files: dict[str, dict | str] = {}
    meta = header(spec)
    for what, derivation in DERIVATIONS.items():
        document, markdown = derivation(spec)
        document = {**document, "derived_from": meta}
        files[f"{stem(spec)}.{what}.json"] = document
        files[f"{stem(spec)}.{what}.md"] = (
            f"<!-- derived by robotspec {meta['robotspec']} from {meta['spec']} "
            f"(sha256 {meta['sha256']}); refresh with `robotspec derive` -->\n\n" + markdown)
    return files


def write_derived(spec: RobotSpec, directory: str) -> list[str]:
    """Write derive(spec) into ``directory``, every file or none (robotspec.spec.output); returns the paths."""
    from robotspec.render.common import to_json
    try:
        os.makedirs(directory, exist_ok=True)
    except OSError as exc:
        raise RobotspecError(f"cannot create {directory}: {exc.strerror or exc}") from None
    files = {os.path.join(directory, name): to_json(content) if isinstance(content, dict) else content
             for name, content in derive(spec).items()}
    write_files(files)
    return list(files)


def check_against(spec: RobotSpec, directory: str) -> DiffResult:
    """Re-derive ``spec`` and diff it against the committed files in ``directory``."""
    if not os.path.isdir(directory):
        raise RobotspecError(f"--against {directory}: not a directory of derived files")
    derived = {name: doc for name, doc in derive(spec).items() if name.endswith(".json")}
    prefix = stem(spec) + "."
    committed = {name for name in os.listdir(directory)
                 if name.startswith(prefix) and name.endswith(".json") and "." not in name[len(prefix):-5]}
    pairs = [(name, read_document(os.path.join(directory, name)) if name in committed else None, derived.get(name))
             for name in sorted(set(derived) | committed)]
    return diff_documents(pairs, directory, spec.path)
