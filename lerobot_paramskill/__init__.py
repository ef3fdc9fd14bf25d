"""ParamSkill: the paper's goal-parameterised visuomotor policy as a LeRobot plugin."""
