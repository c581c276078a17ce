"""What runs write: output folders and their locks, results files, vehicle and run files, progress."""
