"""Vehicles are values: built once, never changed in place."""


class Immutable:
    """Mixin: attributes may be set until ``_frozen`` is set true (at the end of ``__init__``), never after.

    A changed vehicle would silently disagree with the parameters its compiled kernels were given; a new vehicle
    is built instead.
    """

    def __setattr__(self, key, value):
        if getattr(self, "_frozen", False):
            raise AttributeError(f"{type(self).__name__} is immutable; build a new vehicle instead")
        object.__setattr__(self, key, value)
