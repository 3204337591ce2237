"""Figure 5's joint-angle rows name the human data their numbers come from (the default norm: adults, Bovi
2011), not the children's set (Schwartz 2008) that only the joint-moment band uses."""

import inspect
import tomllib

from reflexwalk.gait.cycles import joint_angle_correlation
from reflexwalk.gait.norms import DEFAULT_NORM, NORM_LABELS
from reflexwalk.reproduce import fbl_results
from reflexwalk.resources import project_dir


def test_the_angle_correlation_uses_the_default_norm_and_fig5_says_which() -> None:
    assert inspect.signature(joint_angle_correlation).parameters["norm"].default == DEFAULT_NORM == "bovi2011"
    values = tomllib.loads((project_dir() / "orchestration" / "reproduce" / "paper_values.toml").read_text())
    assert "Bovi 2011" in values["fig5"]["hip_angle_r"]["why"]
    assert "Schwartz" not in values["fig5"]["hip_angle_r"]["why"]
    source = inspect.getsource(fbl_results.fig5)
    assert "NORM_LABELS[DEFAULT_NORM]" in source and "Schwartz" not in source
    assert "Bovi 2011" in NORM_LABELS[DEFAULT_NORM]
