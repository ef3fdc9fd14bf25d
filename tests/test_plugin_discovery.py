"""LeRobot discovers the plugin from the installed distribution, as `lerobot-train` does."""

import subprocess
import sys
import textwrap


def _run_in_fresh_interpreter(code: str) -> str:
    result = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_register_third_party_plugins_imports_our_module():
    out = _run_in_fresh_interpreter(
        """
        import sys
        from lerobot.utils.import_utils import register_third_party_plugins
        register_third_party_plugins()
        print("lerobot_policy_paramskill" in sys.modules)
        """
    )
    assert out.strip().splitlines()[-1] == "True"
