"""The ground floor every layer shares: body layout, Trajectory, errors, files, option declarations, the C core binding. Imports nothing else of hexcpg."""
