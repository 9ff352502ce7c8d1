"""``exeplan dashboard``: the Streamlit dashboards over every stage, on localhost."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

from exeplan.commands import UserError, add_workspace_argument, needs, workspace_of
from exeplan.workspace import ENV_VAR

DEFAULT_PORT = 8501


def app_path() -> Path:
    """The Streamlit script of the dashboards (``exeplan/dashboards/app.py``)."""
    import exeplan.dashboards

    return Path(exeplan.dashboards.__file__).resolve().parent / "app.py"


def streamlit_command(workspace: Path, port: int) -> list[str]:
    """The ``streamlit run`` command line: headless, bound to 127.0.0.1, no usage statistics, no deploy button."""
    return [sys.executable, "-m", "streamlit", "run", str(app_path()),
            "--server.headless", "true", "--server.address", "127.0.0.1", "--server.port", str(port),
            "--browser.gatherUsageStats", "false", "--client.toolbarMode", "minimal",
            "--", "--workspace", str(workspace)]


#: ``exeplan dashboard --help``: what the command does.
_DESCRIPTION = """\
Start the Streamlit dashboards over every stage of the workspace on
http://127.0.0.1:PORT: collection (batches, workers, quality flags, review), annotation
(labelling with dependency trees, self-training curve, crowd agreement), training (MLflow
runs, MLN weights, top features), evaluation (Tables 3-5 beside the paper, confusion
matrices, error browser), the planner (type an instruction, set the world, validate the
plan in simulation) and export. Stop it with Ctrl+C (or a SIGTERM to its PID)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("dashboard", help="start the dashboards (Streamlit) on localhost",
                              description=_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_workspace_argument(p)
    p.add_argument("--port", type=int, default=DEFAULT_PORT, metavar="N",
                   help=f"port on 127.0.0.1 (default: {DEFAULT_PORT})")
    p.set_defaults(func=_run)
    needs(p, ("dashboard",))


def _run(args: argparse.Namespace) -> int:
    if not 0 < args.port < 65536:
        raise UserError(f"--port must be between 1 and 65535, not {args.port}")
    ws = workspace_of(args)
    if not ws.root.is_dir():
        raise UserError(f"the workspace {ws.root} does not exist: run `exeplan reproduce` (or a stage) first")
    # The workspace goes both as the script's argument and in the environment, so that every page
    # (and any child process) finds it.
    env = dict(os.environ, **{ENV_VAR: str(ws.root)})
    print(f"exeplan dashboard on http://127.0.0.1:{args.port} (workspace {ws.root}); stop with Ctrl+C",
          flush=True)
    return start_streamlit(streamlit_command(ws.root, args.port), env)


def start_streamlit(command: list[str], env: dict[str, str]) -> int:
    """Run Streamlit in place of this process (POSIX), so that a signal to its PID stops the server.

    A child process would keep serving after ``kill`` on the ``exeplan dashboard`` PID. Where there is
    no real ``exec`` (Windows spawns a new process), Streamlit runs as a child and its exit code is returned.
    """
    if os.name == "posix":
        os.execve(command[0], command, env)  # does not return
    return subprocess.run(command, env=env, check=False).returncode
