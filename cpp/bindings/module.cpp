// The _core extension module: every area except the GPL CGAL code (see csg.cpp).
#include <pybind11/stl.h>

#include <chrono>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "shapekit/build_info.hpp"
#include "shapekit/error.hpp"
#include "shapekit/files.hpp"
#include "shapekit/interrupt.hpp"

namespace py = pybind11;
using namespace shapekit;

namespace {

// A C++ allocation failure as a MemoryError naming the operation: the Python function that called
// into the core (the innermost Python frame, the C++ call having none of its own). Registered in
// pybind11's shared translators, so it serves the _cgal module too.
void memory_error(const std::string& what) {
  std::string operation = "shapekit's C++ core";
  try {
    py::object frame = py::module_::import("sys").attr("_getframe")(0);
    py::object code = frame.attr("f_code");
    const py::object name = py::hasattr(code, "co_qualname") ? code.attr("co_qualname") : code.attr("co_name");
    operation = py::str(frame.attr("f_globals").attr("get")("__name__", "shapekit")).cast<std::string>() + "." +
                name.cast<std::string>();
  } catch (const py::error_already_set&) {
  }
  PyErr_SetString(PyExc_MemoryError, ("out of memory in " + operation + ": " + what).c_str());
}

// The exception a signal handler raised during a C++ call (KeyboardInterrupt from Ctrl-C, or
// whatever the program's own handler raises), held from the poll until the call unwinds to the
// binding boundary on the same thread.
thread_local PyObject* pending_type = nullptr;
thread_local PyObject* pending_value = nullptr;
thread_local PyObject* pending_traceback = nullptr;

void hold_pending_error() {
  Py_XDECREF(pending_type);
  Py_XDECREF(pending_value);
  Py_XDECREF(pending_traceback);
  PyErr_Fetch(&pending_type, &pending_value, &pending_traceback);
}

void drop_pending_error() {
  Py_CLEAR(pending_type);
  Py_CLEAR(pending_value);
  Py_CLEAR(pending_traceback);
}

// The innermost progress scope Python opened on this thread: its callback is called from the poll,
// on this thread with the GIL taken, at most every `interval`.
struct ProgressHook {
  PyObject* callback = nullptr;  // borrowed from the PythonProgress that owns the hook
  std::shared_ptr<Progress> progress;
  std::chrono::steady_clock::duration interval{};
  std::chrono::steady_clock::time_point next{};
  ProgressHook* previous = nullptr;
};
thread_local ProgressHook* progress_hook = nullptr;

// Calls the hook's callback with the fraction done; a False result or an exception cancels the call,
// the exception (or shapekit.errors.Cancelled) waiting for the boundary. Needs the GIL.
void call_progress(ProgressHook& hook) {
  const double fraction = hook.progress->fraction();
  PyObject* value = PyFloat_FromDouble(fraction);
  PyObject* result = value ? PyObject_CallOneArg(hook.callback, value) : nullptr;
  Py_XDECREF(value);
  if (result == Py_False) {
    PyObject* errors = PyImport_ImportModule("shapekit.errors");
    PyObject* cls = errors ? PyObject_GetAttrString(errors, "Cancelled") : nullptr;
    PyObject* error = cls ? PyObject_CallFunction(cls, "sd", "cancelled by the progress callback", fraction) : nullptr;
    if (error) PyErr_SetObject(cls, error);
    Py_XDECREF(error);
    Py_XDECREF(cls);
    Py_XDECREF(errors);
  }
  if (result == nullptr || result == Py_False) {
    hold_pending_error();
    hook.progress->cancel();
  }
  Py_XDECREF(result);
}

// shapekit::interruption_point's poll: on a thread that runs Python code, take the GIL for a
// moment and run the pending signal handlers. Python runs them on the main thread only; on other
// threads (TBB's workers have no Python thread state) this is a no-op, and those threads stop
// when the main thread's poll has seen a signal.
bool poll_python_signals() {
#if PY_VERSION_HEX >= 0x030D0000
  if (Py_IsFinalizing()) return false;
#else
  if (_Py_IsFinalizing()) return false;
#endif
  if (PyGILState_GetThisThreadState() == nullptr) return false;
  ProgressHook* hook = progress_hook;
  const auto now = std::chrono::steady_clock::now();
  const bool report = hook && now >= hook->next && !hook->progress->cancelled();
  const PyGILState_STATE state = PyGILState_Ensure();
  const bool raised = PyErr_CheckSignals() != 0;
  if (raised) {
    hold_pending_error();
  } else if (report) {
    hook->next = now + hook->interval;
    call_progress(*hook);
  }
  PyGILState_Release(state);
  return raised;
}

// _core.ProgressScope: Python's side of a ProgressScope (see shapekit/_progress.py), entered and
// exited on one thread around the core calls of one operation.
class PythonProgress {
 public:
  PythonProgress(py::object callback, double interval) : callback_(std::move(callback)) {
    if (!PyCallable_Check(callback_.ptr())) throw py::type_error("progress must be a callable taking a fraction");
    if (!(interval >= 0.0 && interval <= 3600.0))
      throw py::value_error("progress interval must be in [0, 3600] seconds, got " + std::to_string(interval));
    hook_.callback = callback_.ptr();
    hook_.interval =
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(interval));
  }

  void enter() {
    if (scope_) throw py::value_error("this progress scope is already open");
    scope_ = std::make_unique<ProgressScope>();
    hook_.progress = scope_->progress();
    hook_.next = std::chrono::steady_clock::now() + hook_.interval;
    hook_.previous = progress_hook;
    progress_hook = &hook_;
  }

  // Closes the scope; when the operation returned normally but the callback had cancelled it
  // (no interruption point came after), raises what the callback asked for.
  void exit(bool failed) {
    if (!scope_) return;
    progress_hook = hook_.previous;
    scope_.reset();
    if (!hook_.progress->cancelled() || !pending_type) return;
    if (failed) {
      drop_pending_error();
      return;
    }
    PyErr_Restore(pending_type, pending_value, pending_traceback);
    pending_type = pending_value = pending_traceback = nullptr;
    throw py::error_already_set();
  }

  void stage(double begin, double end) {
    if (scope_) scope_->stage(begin, end);
  }

  double fraction() const { return hook_.progress ? hook_.progress->fraction() : 0.0; }

 private:
  py::object callback_;
  ProgressHook hook_;
  std::unique_ptr<ProgressScope> scope_;
};

// shapekit::Interrupted at the boundary: the exception the signal handler raised, or
// KeyboardInterrupt when another thread of the call saw the stop first.
void interrupted() {
  clear_interrupt();
  if (pending_type) {
    PyErr_Restore(pending_type, pending_value, pending_traceback);
    pending_type = pending_value = pending_traceback = nullptr;
  } else {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
  }
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "shapekit's C++ core (OpenMesh, OpenSubdiv, OpenVDB, Embree, TBB). Use the shapekit package, not this.";

  // The exception classes live in Python (shapekit.errors) so that they carry docstrings and
  // attributes; C++ exceptions become them here, at the boundary.
  py::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const FormatError& e) {
      // Paths are bytes from the file system: decoded as os.fsdecode does, so that a file name
      // that is not UTF-8 comes back as the same str the caller gave.
      auto fs_str = [](const std::string& s) {
        PyObject* o = PyUnicode_DecodeFSDefaultAndSize(s.data(), static_cast<Py_ssize_t>(s.size()));
        if (!o) throw py::error_already_set();
        return py::reinterpret_steal<py::str>(o);
      };
      py::object errors = py::module_::import("shapekit.errors");
      const auto* file = dynamic_cast<const FileError*>(&e);
      py::object cls = file ? errors.attr("file_error_class")(file->os_error) : errors.attr("MeshFormatError");
      py::object error =
          file ? cls(fs_str(e.what()), fs_str(e.path), e.line, e.byte_offset, fs_str(e.reason), file->os_error)
               : cls(fs_str(e.what()), fs_str(e.path), e.line, e.byte_offset, fs_str(e.reason));
      PyErr_SetObject(cls.ptr(), error.ptr());
    } catch (const NonManifoldError& e) {
      py::object cls = py::module_::import("shapekit.errors").attr("NonManifoldError");
      py::object error = cls(e.what(), e.faces);
      PyErr_SetObject(cls.ptr(), error.ptr());
    } catch (const Interrupted&) {
      interrupted();
    } catch (const std::bad_alloc&) {
      memory_error("an allocation failed (std::bad_alloc)");
    } catch (const std::length_error& e) {
      memory_error(std::string("an array would exceed the largest size (") + e.what() + ")");
    }
  });

  set_interrupt_poll(&poll_python_signals);

  py::class_<PythonProgress>(m, "ProgressScope",
                             "Reports the fraction done of the core calls made inside it to a Python callable "
                             "(shapekit._progress.operation; not for direct use).")
      .def(py::init<py::object, double>(), py::arg("callback"), py::arg("interval") = 0.1)
      .def(
          "__enter__",
          [](PythonProgress& p) -> PythonProgress& {
            p.enter();
            return p;
          },
          py::return_value_policy::reference)
      .def("__exit__",
           [](PythonProgress& p, const py::object& type, const py::object&, const py::object&) {
             p.exit(!type.is_none());
             return false;
           })
      .def("stage", &PythonProgress::stage, py::arg("begin"), py::arg("end"),
           "The part [begin, end] of the fraction the next core calls fill.")
      .def_property_readonly("fraction", &PythonProgress::fraction, "The fraction done so far, 0 to 1.");

  m.def("version", &version, "shapekit's version, as the core was built.");
  m.def("library_versions", &library_versions, "{name: version} of the libraries the core was built with.");
  bindings::bind_mesh(m);
  bindings::bind_io(m);
  bindings::bind_repair(m);
  bindings::bind_topology(m);
  bindings::bind_structures(m);
  bindings::bind_subdivision(m);
  bindings::bind_rays(m);
  bindings::bind_volume(m);
  bindings::bind_render(m);
  bindings::bind_curves(m);
  bindings::bind_surfaces(m);
  bindings::bind_fractals(m);
  bindings::bind_raster(m);
  bindings::bind_pointcloud(m);
  bindings::bind_processing(m);
  bindings::bind_graph(m);
  bindings::bind_polygons(m);
  bindings::bind_animation(m);
  bindings::bind_octree(m);
}
