"""The paper's protocol as one command: configs, a resumable runner, its store and the report.

``habc-gym experiment CONFIG.yaml --out DIR`` (:func:`~habc_gym.experiments.runner.run_experiment`)
and ``habc-gym report DIR --out REPORT_DIR`` (:func:`~habc_gym.experiments.report.write_report`).
"""

from habc_gym.experiments.config import ExperimentConfig, InstanceSpec, load_config
from habc_gym.experiments.runner import ExperimentSummary, run_experiment
from habc_gym.experiments.store import RunStore, read_runs

__all__ = ["ExperimentConfig", "ExperimentSummary", "InstanceSpec", "RunStore", "load_config", "read_runs",
           "run_experiment"]
