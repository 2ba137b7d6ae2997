"""The experiment runner: phases, trials and outputs; knows no MuJoCo or OpenCV."""
