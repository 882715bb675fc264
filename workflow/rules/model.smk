# Model stage (thesis Chapter 3): figures and tables computed from the extended Hynes-Greitzer model alone.
