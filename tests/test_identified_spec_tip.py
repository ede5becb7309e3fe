"""identify -o FILE.yaml on a URDF read with --tip: the written spec is the chain that was fitted.

The URDF is typed here: a three-joint chain base -> upper -> fore -> hand, so its default
tip is ``hand``; ``--tip fore`` makes ``fore`` the end effector (the tree keeps every
link). The written spec must name that end effector, as the robot that was fitted does,
and its regressor times its parameters must give the fitted torques, which ties each
written mass and inertia to its own link.
"""

from __future__ import annotations

import json

import numpy as np

from robotspec.identify.excitation import spec_beta
from robotspec.identify.identification import regression
from robotspec.spec.configuration import substitution
from robotspec.spec.loader import load_spec

URDF = """<robot name="three-link">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0 0 0.15"/><mass value="2.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.12 0 0"/><mass value="1.5"/>
      <inertia ixx="0.003" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="hand">
    <inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j3" type="revolute"><parent link="fore"/><child link="hand"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
</robot>
"""


def test_identify_a_urdf_with_tip_writes_that_chain(cli, tmp_path):
    urdf = tmp_path / "three-link.urdf"
    urdf.write_text(URDF)
    rng = np.random.default_rng(5)
    rows = rng.uniform(-1.5, 1.5, size=(60, 9))            # q1 q2 q3, their rates and accelerations
    tau = rng.normal(size=(60, 3))                          # any torques: the check is the fit's own prediction
    data = tmp_path / "run.csv"
    names = ("j1", "j2", "j3")
    header = [*names, *(f"{c}_dot" for c in names), *(f"{c}_ddot" for c in names), *(f"tau_{c}" for c in names)]
    data.write_text(",".join(header) + "\n" + "\n".join(",".join(repr(float(x)) for x in [*r, *t])
                                                        for r, t in zip(rows, tau)) + "\n")
    out = tmp_path / "identified.yaml"
    result = cli("identify", urdf, data, "--tip", "fore", "--method", "ols", "-o", out, "-f", "json")
    assert result.status == 0, result
    written = load_spec(out)
    assert written.coordinate_names == names
    assert [link.name for link in written.links] == ["upper", "fore", "hand"]
    assert written.links[written.end_effector - 1].name == "fore"
    estimate = np.array([p["estimate"] for p in json.loads(result.stdout)["base_parameters"]])
    fitted_spec = load_spec(urdf, tip="fore")
    values = substitution(fitted_spec, {}, numeric=True)
    fitted = regression(fitted_spec, values, numeric=True)
    prediction = fitted.kernel(values, ("Yb",))(rows)["Yb"] @ estimate
    values = substitution(written, {}, numeric=True)
    again = regression(written, values, numeric=True)
    reproduced = again.kernel(values, ("Y",))(rows)["Y"] @ spec_beta(again, values)
    np.testing.assert_allclose(reproduced, prediction, rtol=0, atol=1e-9 * np.max(np.abs(prediction)))


def test_spec_text_is_the_loaded_text_or_refused(tmp_path):
    """spec_text gives back the bytes the robot was loaded from; a file edited since is refused, located."""
    import pytest
    from robotspec.spec.errors import SpecError
    from robotspec.spec.loader import spec_text
    urdf = tmp_path / "three-link.urdf"
    urdf.write_text(URDF)
    robot = load_spec(urdf, tip="fore")
    assert spec_text(robot, "fore").endswith("end_effector: \"fore\"\n")
    with pytest.raises(SpecError, match="the file changed after it was read"):
        spec_text(robot)                    # the default tip's document is another text
    urdf.write_text(URDF.replace('value="2.0"', 'value="2.5"'))
    with pytest.raises(SpecError, match="the file changed after it was read") as error:
        spec_text(robot, "fore")
    assert error.value.diagnostics[0].line == 1
