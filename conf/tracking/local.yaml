# MLflow store: SQLite under the project's outputs/ (browse with `make ui`).
# For a team, point uri at a tracking server: tracking.uri=http://host:5000
defaults:
  - /schema.tracking
uri: sqlite:///${project_root:}/outputs/mlflow.db
