# An instance file: the study's HDF5 layout (group Instance or atm-instance), or atmexp JSON.
# Usage: atmexp instance=file instance.path=/path/to/instance.h5   (instance.format: auto | hdf5 | json)
defaults:
  - /schema.instance.file
kind: file
