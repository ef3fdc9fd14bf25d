"""Scripted-expert demonstrations into LeRobotDataset v3."""
