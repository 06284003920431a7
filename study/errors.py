"""The one error type of bad user input, shared by every layer."""


class InputError(ValueError):
    """Bad user input: the message names the bad value; the CLI prints it and exits 2."""
