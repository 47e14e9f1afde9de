"""Robot configurations, launch files and gaitctl, the command line of the running gait suite.."""
