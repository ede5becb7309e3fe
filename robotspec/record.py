"""A sweep or a simulation -> a rerun recording (.rrd); the only module that imports rerun.

Everything is computed first (robotspec.sweep); this module only sends the
arrays, as columns (``send_columns``), through an explicit
:class:`rerun.RecordingStream`, never the global one. The recording id is
derived from the spec's content and the sweep (kind, range, steps, seed,
parameter values), so two identical sweeps give recordings that
``rerun rrd compare`` finds equal.

Timeline: ``step`` (a sequence, 0 .. N-1; step 0 is the first configuration).

Entity paths (stable; i is the 1-based link index, q a coordinate's name):

============================== ==========================================================
``/robot/name``                static text: the spec's name, description and source
``/robot/dh``                  static markdown: the DH table (as ``robotspec info -f markdown``)
``/robot/sweep``               static text: what was swept (kind, range, steps, seed, parameters;
                               a ``--line``'s ends and its events: where it crosses a
                               singularity or leaves the workspace)
``/world``                     static view coordinates: right-handed, up against gravity
                               when gravity lies along an axis, else z up
``/world/frames/0``            static Transform3D: the base transform, drawn as axes
``/world/frames/{i}``          Transform3D per step: H_0^i, drawn as axes
``/world/frames/ee``           Transform3D per step: the end effector (tool included), axes
``/world/links``               LineStrips3D per step: each link from its parent frame's origin
                               to its own (and the tool, if any)
``/world/end_effector``        Points3D per step: the end-effector position
``/world/trail``               Points3D per step: the same positions, shown up to the time
                               cursor (a random-sample sweep shows all of them: the workspace)
``/plots/joints/{q}``          Scalars: each coordinate's value
``/plots/sweep/{name}``        Scalars: the swept value (the joint's value, or the path
                               parameter ``s``); absent for random samples
``/plots/jacobian/manipulability``  Scalars: sqrt(det(J_t J_t^T)) (Yoshikawa)
``/plots/jacobian/det``        Scalars: det J_t, when the task Jacobian J_t is square
``/plots/jacobian/sigma_min``  Scalars: the smallest singular value of J_t
``/plots/gravity/{q}``         Scalars: the gravity torque g_q(q), when dynamics were given
``/plots/line/branch``         Scalars: the index of the ik branch followed (``--line``)
============================== ==========================================================

A simulation (``robotspec simulate -o run.rrd``, :meth:`RecordingFile.write_simulation`) has
the entity paths above (its configurations are the simulated steps, ``/robot/sweep`` says
the integrator, step, duration, input and start) on the timelines ``step`` and ``time``
(simulated seconds), and per coordinate q ``/plots/velocity/{q}`` and ``/plots/torque/{q}``,
``/plots/energy/kinetic``, ``/plots/energy/potential``, ``/plots/energy/total`` (E = T + V),
``/plots/energy/conserved`` (E - W_in + W_diss) and ``/plots/drift/relative`` (Scalars); its
blueprint shows those plots instead of the Jacobian measures.

A fit (``robotspec identify -o fit.rrd``, :meth:`RecordingFile.write_fit`) has the timeline
``sample`` (0 .. N-1) and, when the data has a ``t`` column, ``time`` (seconds); per
coordinate q ``/fit/{q}/measured``, ``/fit/{q}/predicted`` (Yb beta_b at the estimate) and
``/fit/{q}/residual`` (Scalars), and ``/fit/summary`` (static text: method, condition number).

Positions and rotations are stored as float32, rerun's type for them.
"""

from __future__ import annotations

import hashlib
import json
import re
import uuid

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from robotspec.spec.errors import RobotspecError
from robotspec.render.common import render_info
from robotspec.spec.loader import RobotSpec
from robotspec.spec.output import Staged
from robotspec.sweep import Progress, SweepResult

APPLICATION_ID = "robotspec"
TIMELINE = "step"
TIME_TIMELINE = "time"
"""A simulation's second timeline: simulated seconds."""
SEND_ROWS = 25000
"""Steps sent per ``send_columns`` call (and per progress report)."""
AXIS_FRACTION = 0.1
"""Frame axes are drawn this fraction of the robot's reach long."""
DEFAULT_VIEWER = "rerun+http://127.0.0.1:9876/proxy"
JACOBIAN_ROWS = ("vx", "vy", "vz", "wx", "wy", "wz")


def recording_id(result: SweepResult) -> str:
    """A UUID derived from the spec's bytes, the sweep's description and the parameter values."""
    identity = {
        "spec": result.spec.content_hash,
        "sweep": result.configurations.description,
        "parameters": result.kinematics.parameters,
        "gravity": result.gravity is not None,
    }
    digest = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).digest()
    return str(uuid.UUID(bytes=digest[:16]))


def recording_name(result: SweepResult) -> str:
    described = dict(result.configurations.description)
    kind = described["kind"]
    if kind == "joint":
        what = f"{described['joint']} from {described['from']} to {described['to']}"
    elif kind == "path":
        what = f"path {described['path']}"
    elif kind == "line":
        what = f"line {described['line']} ({described['branch']})"
    elif kind == "simulation":
        what = f"simulation ({described['integrator']}, {described['duration']} s)"
    else:
        what = f"{described['samples']} samples, seed {described['seed']}"
    return f"{result.spec.name}: {what}"


def blueprint(result: SweepResult) -> rrb.Blueprint:
    """The 3D view beside the plots (joints, Jacobian measures, gravity), the DH table below."""
    if result.configurations.kind == "samples":
        trail = rrb.VisibleTimeRanges(timeline=TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                                      end=rrb.TimeRangeBoundary.infinite())
    else:
        trail = rrb.VisibleTimeRanges(timeline=TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                                      end=rrb.TimeRangeBoundary.cursor_relative(seq=0))
    plots = [rrb.TimeSeriesView(origin="/plots/joints", name="joint values")]
    if result.configurations.kind == "simulation":
        plots += [rrb.TimeSeriesView(origin="/plots/velocity", name="joint rates qd"),
                  rrb.TimeSeriesView(origin="/plots/torque", name="torques tau"),
                  rrb.TimeSeriesView(origin="/plots/energy", name="energy"),
                  rrb.TimeSeriesView(origin="/plots/drift", name="energy drift")]
    else:
        plots.append(rrb.TimeSeriesView(origin="/plots/jacobian", name="Jacobian measures"))
    if result.gravity is not None:
        plots.append(rrb.TimeSeriesView(origin="/plots/gravity", name="gravity torques g(q)"))
    if result.configurations.series:
        plots.append(rrb.TimeSeriesView(origin="/plots/line", name="ik branch followed"))
    plots.append(rrb.Tabs(rrb.TextDocumentView(origin="/robot/dh", name="DH table"),
                          rrb.TextDocumentView(origin="/robot/sweep", name=result.configurations.kind),
                          rrb.TextDocumentView(origin="/robot/name", name="robot")))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/world", name=result.spec.name, overrides={"/world/trail": trail}),
            rrb.Vertical(*plots),
            column_shares=[3, 2],
        ),
    )


def _view_coordinates(result: SweepResult):
    up = result.kinematics.up_axis
    choices = {(0, 1): rr.ViewCoordinates.RIGHT_HAND_X_UP, (0, -1): rr.ViewCoordinates.RIGHT_HAND_X_DOWN,
               (1, 1): rr.ViewCoordinates.RIGHT_HAND_Y_UP, (1, -1): rr.ViewCoordinates.RIGHT_HAND_Y_DOWN,
               (2, -1): rr.ViewCoordinates.RIGHT_HAND_Z_DOWN}
    return choices.get(up, rr.ViewCoordinates.RIGHT_HAND_Z_UP)


def _sweep_text(result: SweepResult) -> str:
    lines = [f"{key}: {value}" for key, value in result.configurations.description]
    if result.configurations.events:
        from robotspec.render.ik import line_event_text
        lines += [f"event: {line_event_text(*event)}" for event in result.configurations.events]
    lines += [f"parameter {name} = {value}" for name, value in result.kinematics.parameters]
    rows = ", ".join(JACOBIAN_ROWS[r] for r in result.kinematics.task_rows)
    lines.append(f"task Jacobian rows: {rows}")
    return "\n".join(lines) + "\n"


def _axis_length(result: SweepResult) -> float:
    base = result.kinematics.base[:3, 3]
    reach = max(float(np.max(np.linalg.norm(result.frames[:, :, :3, 3] - base, axis=-1), initial=0.0)),
                float(np.max(np.linalg.norm(result.end_effector[:, :3, 3] - base, axis=-1), initial=0.0)))
    return AXIS_FRACTION * reach if reach > 0 else AXIS_FRACTION


def _mat3x3(rotations: np.ndarray) -> pa.Array:
    """(N, 3, 3) rotations as rerun's TransformMat3x3 arrow array (column-major, float32).

    Built directly: rerun's own conversion walks the matrices one by one in Python.
    """
    flat = np.ascontiguousarray(rotations.transpose(0, 2, 1), dtype=np.float32).reshape(-1)
    return pa.FixedSizeListArray.from_arrays(pa.array(flat), type=rr.components.TransformMat3x3Batch._ARROW_DATATYPE)


def _strips(segments: np.ndarray) -> pa.Array:
    """(M, 2, 3) segments as rerun's LineStrip3D arrow array of two-point strips."""
    strip_type = rr.components.LineStrip3DBatch._ARROW_DATATYPE
    points = pa.FixedSizeListArray.from_arrays(
        pa.array(np.ascontiguousarray(segments, dtype=np.float32).reshape(-1)), type=strip_type.value_type)
    offsets = pa.array(np.arange(0, 2 * len(segments) + 1, 2, dtype=np.int32))
    return pa.ListArray.from_arrays(offsets, points, type=strip_type)


def _send_static(stream: rr.RecordingStream, result: SweepResult) -> None:
    spec: RobotSpec = result.spec
    about = "\n".join(line for line in (spec.name, spec.description, spec.source and f"source: {spec.source}") if line)
    stream.log("/robot/name", rr.TextDocument(about + "\n"), static=True)
    stream.log("/robot/dh", rr.TextDocument(render_info(spec, "markdown"), media_type=rr.MediaType.MARKDOWN),
               static=True)
    stream.log("/robot/sweep", rr.TextDocument(_sweep_text(result)), static=True)
    stream.log("/world", _view_coordinates(result), static=True)
    axes = rr.TransformAxes3D(_axis_length(result))
    base = result.kinematics.base
    stream.log("/world/frames/0", rr.Transform3D(translation=base[:3, 3], mat3x3=base[:3, :3]), axes, static=True)
    for i in range(1, len(spec.links) + 1):
        stream.log(f"/world/frames/{i}", axes, static=True)
    stream.log("/world/frames/ee", axes, static=True)
    stream.log("/world/end_effector", rr.Points3D.from_fields(radii=rr.components.Radius.ui_points(6.0),
                                                               colors=[255, 140, 0]), static=True)
    stream.log("/world/trail", rr.Points3D.from_fields(radii=rr.components.Radius.ui_points(2.0),
                                                        colors=[255, 200, 120]), static=True)


def _transform(stream, path, index, matrices) -> None:
    stream.send_columns(path, indexes=index, columns=rr.Transform3D.columns(
        translation=np.ascontiguousarray(matrices[:, :3, 3], dtype=np.float32), mat3x3=_mat3x3(matrices[:, :3, :3])))


def _scalars(stream, path, index, values) -> None:
    stream.send_columns(path, indexes=index, columns=rr.Scalars.columns(scalars=values))


def _send_block(stream: rr.RecordingStream, result: SweepResult, segments: np.ndarray, block: slice,
                time: np.ndarray | None = None) -> None:
    """One block of steps; with ``time`` (seconds per step) on the timeline ``time`` as well as ``step``."""
    spec = result.spec
    index = [rr.TimeColumn(TIMELINE, sequence=np.arange(block.start, block.stop))]
    if time is not None:
        index.append(rr.TimeColumn(TIME_TIMELINE, duration=np.asarray(time[block], dtype=float)))
    for i in range(len(spec.links)):
        _transform(stream, f"/world/frames/{i + 1}", index, result.frames[block, i])
    _transform(stream, "/world/frames/ee", index, result.end_effector[block])
    links = segments[block]
    stream.send_columns("/world/links", indexes=index, columns=rr.LineStrips3D.columns(
        strips=_strips(links.reshape(-1, 2, 3))).partition(np.full(len(links), links.shape[1])))
    positions = np.ascontiguousarray(result.end_effector[block, :3, 3], dtype=np.float32)
    for path in ("/world/end_effector", "/world/trail"):
        stream.send_columns(path, indexes=index, columns=rr.Points3D.columns(positions=positions))
    configurations = result.configurations
    for k, name in enumerate(spec.coordinate_names):
        _scalars(stream, f"/plots/joints/{name}", index, configurations.q[block, k])
    if configurations.swept is not None:
        _scalars(stream, f"/plots/sweep/{configurations.swept_name}", index, configurations.swept[block])
    for name, series in configurations.series:
        _scalars(stream, f"/plots/line/{name}", index, series[block])
    _scalars(stream, "/plots/jacobian/manipulability", index, result.manipulability[block])
    _scalars(stream, "/plots/jacobian/sigma_min", index, result.sigma_min[block])
    if result.determinant is not None:
        _scalars(stream, "/plots/jacobian/det", index, result.determinant[block])
    if result.gravity is not None:
        for k, name in enumerate(spec.coordinate_names):
            _scalars(stream, f"/plots/gravity/{name}", index, result.gravity[block, k])


def _viewer_url(address: str) -> str:
    """``host:port`` -> ``rerun+http://host:port/proxy``; a full rerun URL stays as it is."""
    return address if "://" in address else f"rerun+http://{address}/proxy"


def default_path(spec: RobotSpec) -> str:
    """NAME-sweep.rrd in the working directory, NAME the spec's name made a plain file name:
    a spec is untrusted, and its name must not steer the file elsewhere (``name: ../../x``)."""
    name = re.sub(r"[^\w.-]", "_", spec.name).lstrip(".") or "robot"
    return f"{name}-sweep.rrd"


class RecordingFile:
    """The .rrd file at ``path``, written whole or not at all (robotspec.spec.output).

    Entering checks ``path`` and claims a temporary file next to it (so an
    unwritable path, a link or a special file fails before any work);
    :meth:`write` streams a sweep into it; leaving without an error fsyncs it
    and renames it into place, leaving with one removes it::

        with RecordingFile("arm.rrd") as recording:
            recording.write(evaluate(...))
    """

    def __init__(self, path: str):
        self.path = path
        self._stage = Staged(path)
        self.recording_id: str | None = None

    def __enter__(self) -> RecordingFile:
        self._stage.__enter__()
        return self

    def __exit__(self, kind, error, traceback) -> None:
        try:
            if kind is None and self.recording_id is not None:
                self._stage.commit()
        finally:
            self._stage.__exit__(kind, error, traceback)

    def write_fit(self, spec: RobotSpec, fit, measured: np.ndarray, predicted: np.ndarray,
                  time: np.ndarray | None = None, names=None) -> str:
        """Send an identification fit (robotspec.identify.fit.Fit): measured and predicted torques, (N, n) each,
        one column per name of ``names`` (default the coordinates; a closed chain's actuated ones)."""
        digest = hashlib.sha256(json.dumps([spec.content_hash, fit.method, measured.tolist()]).encode())
        self.recording_id = str(uuid.UUID(digest.hexdigest()[:32]))
        stream = rr.RecordingStream(APPLICATION_ID, recording_id=self.recording_id, send_properties=False)
        stream.set_sinks(rr.FileSink(self._stage.partial))
        stream.send_recording_name(f"{spec.name} identification ({fit.method})")
        stream.log("/fit/summary", rr.TextDocument(
            f"{spec.name}: {fit.method}, {fit.samples} samples, condition number {fit.condition_number:.4g}"),
            static=True)
        indexes = [rr.TimeColumn("sample", sequence=np.arange(fit.samples))]
        if time is not None:
            indexes.append(rr.TimeColumn("time", duration=np.asarray(time, dtype=float)))
        for k, name in enumerate(spec.coordinate_names if names is None else names):
            for kind, values in (("measured", measured[:, k]), ("predicted", predicted[:, k]),
                                 ("residual", measured[:, k] - predicted[:, k])):
                stream.send_columns(f"/fit/{name}/{kind}", indexes=indexes,
                                    columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))
        stream.flush()
        stream.disconnect()
        return self.recording_id

    def write_simulation(self, result: SweepResult, simulation, *, progress: Progress | None = None) -> str:
        """Send a simulation (robotspec.simulate.run.SimulationResult) whose configurations ``result``
        (kind ``simulation``) evaluated the robot along: the robot moving, and the plots of q, qd,
        tau, the energy and its drift, on the timelines ``step`` and ``time`` (simulated seconds)."""
        self.recording_id = recording_id(result)
        stream = rr.RecordingStream(APPLICATION_ID, recording_id=self.recording_id, send_properties=False)
        stream.set_sinks(rr.FileSink(self._stage.partial), default_blueprint=blueprint(result))
        stream.send_recording_name(recording_name(result))
        _send_static(stream, result)
        segments = result.link_segments()
        names = result.spec.coordinate_names
        for start in range(0, result.steps, SEND_ROWS):
            block = slice(start, min(start + SEND_ROWS, result.steps))
            _send_block(stream, result, segments, block, simulation.t)
            index = [rr.TimeColumn(TIMELINE, sequence=np.arange(block.start, block.stop)),
                     rr.TimeColumn(TIME_TIMELINE, duration=np.asarray(simulation.t[block], dtype=float))]
            for k, name in enumerate(names):
                _scalars(stream, f"/plots/velocity/{name}", index, simulation.qd[block, k])
                _scalars(stream, f"/plots/torque/{name}", index, simulation.tau[block, k])
            for name, series in (("kinetic", simulation.kinetic), ("potential", simulation.potential),
                                 ("total", simulation.energy), ("conserved", simulation.conserved)):
                _scalars(stream, f"/plots/energy/{name}", index, series[block])
            _scalars(stream, "/plots/drift/relative", index, simulation.drift[block])
            if progress is not None:
                progress(block.stop, result.steps)
        stream.flush()
        stream.disconnect()
        return self.recording_id

    def write(self, result: SweepResult, *, spawn: bool = False, connect: str | None = None,
              progress: Progress | None = None) -> str:
        """Send ``result`` to the file (and to a viewer); return the recording id.

        ``spawn`` starts a viewer and streams to it as well; ``connect`` streams
        to the viewer at ADDR (``host:port`` or a ``rerun+http://.../proxy`` URL).
        """
        self.recording_id = recording_id(result)
        stream = rr.RecordingStream(APPLICATION_ID, recording_id=self.recording_id, send_properties=False)
        sinks = [rr.FileSink(self._stage.partial)]
        if spawn:
            rr.spawn(connect=False, recording=stream)  # a viewer for this stream (there is no global one)
            sinks.append(rr.GrpcSink(DEFAULT_VIEWER))
        if connect is not None:
            sinks.append(rr.GrpcSink(_viewer_url(connect)))
        stream.set_sinks(*sinks, default_blueprint=blueprint(result))
        stream.send_recording_name(recording_name(result))
        _send_static(stream, result)
        segments = result.link_segments()
        for start in range(0, result.steps, SEND_ROWS):
            block = slice(start, min(start + SEND_ROWS, result.steps))
            _send_block(stream, result, segments, block)
            if progress is not None:
                progress(block.stop, result.steps)
        try:
            stream.flush()
        except RuntimeError as exc:  # a viewer that cannot be reached
            self.recording_id = None
            raise RobotspecError(f"cannot stream the recording: {exc}") from None
        finally:
            stream.disconnect()
        return self.recording_id
