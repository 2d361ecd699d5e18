// No uninitialised object is reachable from Python. pybind11 lets `T.__new__(T)` make an
// instance whose C++ value was never constructed (its methods would then read raw memory).
// Every bound class gets a `__new__` that constructs the value at once (with the arguments
// given, exactly as T(...) does; pybind11 ignores the second __init__ a call T(...) then
// makes), or raises TypeError for classes made only by factories (Path: make_path). Classes
// that pickle are restored through `_restore`, which fills a fresh instance from its state.
#include <pybind11/eval.h>

#include "common.hpp"

namespace rotsync::python {

void seal_classes(py::module_& m) {
  py::dict scope;
  scope["m"] = m;
  py::exec(R"PY(
def _seal(m):
    seen = set()
    base = None
    def walk(obj):
        nonlocal base
        for name in dir(obj):
            if name.startswith('__'):
                continue
            c = getattr(obj, name, None)
            if (isinstance(c, type) and type(c).__name__ == 'pybind11_type' and c not in seen
                    and getattr(c, '__module__', '').startswith(m.__name__)):
                seen.add(c)
                if base is None:
                    base = next(b for b in c.__mro__ if b.__name__ == 'pybind11_object')
                walk(c)
            elif type(obj) is type(m) and type(c) is type(m) and c is not obj:
                walk(c)
    walk(m)
    make = base.__new__

    def _restore(cls, state):
        obj = make(cls)
        cls.__setstate__(obj, state)
        return obj
    _restore.__module__ = m.__name__
    _restore.__qualname__ = '_restore'
    m._restore = _restore

    for c in seen:
        if c is base:
            continue
        if '__init__' not in c.__dict__:
            def new(cls, *args, _name=c.__name__, **kwargs):
                raise TypeError('rotsync.%s cannot be created directly (no constructor): '
                                'use the function that returns one' % _name)
        else:
            def new(cls, *args, **kwargs):
                obj = make(cls)
                cls.__init__(obj, *args, **kwargs)
                return obj
        c.__new__ = staticmethod(new)
        if '__setstate__' in c.__dict__ and '__getstate__' in c.__dict__:
            c.__reduce_ex__ = lambda self, protocol: (_restore, (type(self), self.__getstate__()))
_seal(m)
)PY",
           scope);
}

}  // namespace rotsync::python
