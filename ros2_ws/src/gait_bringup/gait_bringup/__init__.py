"""Robot configurations, launch files and gaitctl."""
