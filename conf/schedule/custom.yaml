# Your own points (t us, s):  schedule=custom 'schedule.points=[[0,0],[10,0.5],[30,0.5],[40,1]]'
defaults:
  - /schema.schedule.custom
kind: custom
