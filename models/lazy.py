"""Public names of a package, imported on first use (PEP 562 module ``__getattr__``).

`import planner` stays light: casadi, rerun and matplotlib are imported only when a name that needs
them is used (the CLI imports its commands, and so casadi, whatever it is asked). Each package's ``__init__`` lists its names by defining module.
"""

import importlib
import sys


def lazy_exports(package, names_by_module):
    """``(__getattr__, __dir__, __all__)`` for the package ``package``.

    ``names_by_module`` maps a submodule, relative (".scenario"), to the names it defines. A name is
    imported from its submodule on first access and then kept in the package's namespace.
    """
    module_of = {name: module for module, names in names_by_module.items() for name in names}

    def __getattr__(name):
        if name not in module_of:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module_of[name], package), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(module_of))

    return __getattr__, __dir__, sorted(module_of)
