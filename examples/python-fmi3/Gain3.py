from pythonfmu3 import Fmi3Causality, Fmi3Variability, Fmi3Slave, Float64


class Gain3(Fmi3Slave):
    """y = k u, and z integrates y: a small FMI 3.0 model built by another tool (pythonfmu3),
    which the tests run under reach and fmpy (tests/python/test_fmi3_import.py)."""

    author = "reach tests"
    description = "y = k u; z = integral of y"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k = 2.0
        self.u = 0.0
        self.y = 0.0
        self.z = 0.0
        self.time = 0.0
        self.register_variable(Float64("time", causality=Fmi3Causality.independent, variability=Fmi3Variability.continuous))
        self.register_variable(Float64("k", causality=Fmi3Causality.parameter, variability=Fmi3Variability.tunable, start=2.0))
        self.register_variable(Float64("u", causality=Fmi3Causality.input, start=0.0))
        self.register_variable(Float64("y", causality=Fmi3Causality.output))
        self.register_variable(Float64("z", causality=Fmi3Causality.output))

    def do_step(self, current_time, step_size):
        self.y = self.k * self.u
        self.z += self.y * step_size
        return True
