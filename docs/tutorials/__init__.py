"""The tutorial notebooks' folder, a package only so that its conftest is imported as
``tutorials.conftest`` and never shadows ``tests/conftest.py`` (which tests import by name)."""
