"""LeRobot finds the policy, its processors and the optimizer from the installed plugin, as its CLIs do."""

import json
import subprocess
import sys
import textwrap


def test_paramskill_and_novograd_known_after_plugin_registration():
    code = textwrap.dedent(
        """
        import json
        from lerobot.configs import PreTrainedConfig
        from lerobot.optim import OptimizerConfig
        from lerobot.utils.import_utils import register_third_party_plugins

        register_third_party_plugins()
        from lerobot.policies.factory import _make_processors_from_policy_config, get_policy_class

        cfg = PreTrainedConfig.get_choice_class("paramskill")(device="cpu")
        pre, post = _make_processors_from_policy_config(cfg)
        print(json.dumps({
            "policies": sorted(PreTrainedConfig.get_known_choices()),
            "optimizers": sorted(OptimizerConfig.get_known_choices()),
            "policy_class": get_policy_class("paramskill").__name__,
            "preset": cfg.get_optimizer_preset().type,
            "pre_steps": [type(s).__name__ for s in pre.steps],
        }))
        """
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout.strip().splitlines()[-1])
    assert "paramskill" in out["policies"]
    assert "novograd" in out["optimizers"]
    assert out["policy_class"] == "ParamSkillPolicy"
    assert out["preset"] == "novograd"
    assert out["pre_steps"][-1] == "NormalizerProcessorStep"
