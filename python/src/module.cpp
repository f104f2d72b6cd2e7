// The Python module `rigtwin` (docs/python.md): the database reader (database.hpp) and the DEM
// core's scene runner (run_scene.cpp), with the library's exceptions mapped to Python ones that
// keep the library's message:
//   rigtwin::InputError     -> rigtwin.InputError(ValueError), .where = the field, flag or file:line
//   rigtwin::db::Error      -> rigtwin.DatabaseError(RuntimeError), .code = SQLite's extended code
//   sim::InstabilityError   -> rigtwin.InstabilityError(RuntimeError), .step, .suggested_dt_s
#include <pybind11/pybind11.h>
#include <spdlog/spdlog.h>

#include <exception>
#include <string>

#include "database.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/simulation.hpp"

namespace rigtwin::python {

void bind_run_scene(py::module_& m);

namespace {

// The exception classes live as long as the interpreter: owned references kept on purpose, never
// released (a static py::object would be destroyed after Python has shut down).
PyObject* gInputError = nullptr;
PyObject* gDatabaseError = nullptr;
PyObject* gInstabilityError = nullptr;

PyObject* new_exception(py::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string qualified = std::string("rigtwin.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(cls));
  return cls;
}

// Raises `cls(message)` with the attributes set on the instance.
template <class Fill>
void raise(PyObject* cls, const char* message, Fill&& fill) {
  py::object e = py::reinterpret_borrow<py::object>(cls)(message);
  fill(e);
  PyErr_SetObject(cls, e.ptr());
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const InputError& e) {
    raise(gInputError, e.what(), [&](py::object& o) { o.attr("where") = e.where(); });
  } catch (const db::Error& e) {
    raise(gDatabaseError, e.what(), [&](py::object& o) {
      o.attr("code") = e.code();
      o.attr("file") = e.file();
    });
  } catch (const sim::InstabilityError& e) {
    raise(gInstabilityError, e.what(), [&](py::object& o) {
      o.attr("step") = e.step();
      o.attr("suggested_dt_s") = e.suggested_dt_s();
    });
  }
}

}  // namespace

}  // namespace rigtwin::python

PYBIND11_MODULE(rigtwin, m) {
  namespace rp = rigtwin::python;
  m.doc() = "rigtwin's database (experiments, sensor runs, simulations) and DEM core from Python (docs/python.md)";
  rp::gInputError = rp::new_exception(m, "InputError", PyExc_ValueError,
                                      "Bad input (a field, id, scene key or file:line): .where names it.");
  rp::gDatabaseError = rp::new_exception(m, "DatabaseError", PyExc_RuntimeError,
                                         "An SQLite failure (missing file, not a database, locked): .code, .file.");
  rp::gInstabilityError = rp::new_exception(m, "InstabilityError", PyExc_RuntimeError,
                                            "The DEM run became unstable: .step, .suggested_dt_s.");
  pybind11::register_exception_translator(&rp::translate);
  // The libraries log their progress (time step, stages) at info on stderr, which the command
  // shows with --log-level info; in a notebook that is noise, so warnings and errors only.
  spdlog::set_level(spdlog::level::warn);
  m.def(
      "set_log_level",
      [](const std::string& level) {
        const auto l = spdlog::level::from_str(level);
        if (l == spdlog::level::off && level != "off")
          throw rigtwin::InputError("level", "expected trace, debug, info, warn, error, critical or off, got '" + level + "'");
        spdlog::set_level(l);
      },
      pybind11::arg("level"), "the libraries' diagnostics on stderr: trace, debug, info, warn (the default), error, critical, off");
  m.def("latest_schema_version", &rigtwin::db::latest_schema_version,
        "the schema version (PRAGMA user_version) this build writes");
  rp::bind_database(m);
  rp::bind_run_scene(m);
}
