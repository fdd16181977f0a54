"""What every sampled step of a design reports: its time, its length and its speed."""


class SampledStep:
    """A step sampled at times ``t`` (s, from the impact that begins it) with the swing foot's
    position ``foot`` (x along the surface, y over it, m) at each sample."""

    @property
    def step_time(self):
        return float(self.t[-1])

    @property
    def step_length(self):
        return float(self.foot[-1, 0])

    @property
    def mid_step(self):
        """The sample at mid-step, where the phase is half way (the middle one)."""
        return len(self.foot) // 2

    @property
    def speed(self):
        return self.step_length / self.step_time
