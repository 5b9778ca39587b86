"""The ``task`` config group: what a run does, one module per task; each is a short script over the
stages. A task is a function ``run(cfg, rec) → metrics`` registered in :data:`TASKS` with its
config dataclass and its rules; ``samples=True`` marks the tasks that sample with the solver."""

from atmexp.registry import Registry

TASKS = Registry("task", key="task.name", packages=("atmexp.tasks",))
