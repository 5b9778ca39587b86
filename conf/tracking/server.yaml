# A shared MLflow tracking server (start one on loopback with `make server`). Every job of a sweep,
# on any machine, reports to it; set ATMEXP_TRACKING_URI or override tracking.uri.
defaults:
  - /schema.tracking
uri: ${oc.env:ATMEXP_TRACKING_URI,http://127.0.0.1:5001}
