//! A small safe wrapper over the system MuJoCo (feature `mujoco`): an owned [`Model`], a
//! [`Data`] that borrows it, slices for the state arrays, and [`Data::step`] / [`Data::forward`]
//! that turn any MuJoCo warning or non-finite state into an [`Error`] instead of MuJoCo's own
//! silent reset. [`cartpole`] maps polebench's cart-pole state onto the reference model.
//!
//! MuJoCo's warnings are captured by a handler in the shim (so no `MUJOCO_LOG.TXT` appears);
//! its fatal-error handler is left as MuJoCo's default, which ends the process — those errors
//! (allocation failure, corrupt internals) leave nothing a caller could recover.

pub mod cartpole;
mod ffi;

use polebench_core::{Error, Result};
use std::ffi::{CStr, CString};
use std::marker::PhantomData;
use std::os::raw::c_char;
use std::path::Path;
use std::ptr::NonNull;
use std::sync::Once;

/// The cart-pole model the checks and the MuJoCo engine use (`tests/fixtures/cartpole_mj.xml`),
/// compiled into the crate so nothing outside it is read at run time.
pub const CARTPOLE_XML: &str = include_str!("../../../../tests/fixtures/cartpole_mj.xml");

static HANDLERS: Once = Once::new();

fn install_handlers() {
    // SAFETY: sets a global function pointer once, before any model exists.
    HANDLERS.call_once(|| unsafe { ffi::pb_install_handlers() });
}

/// MuJoCo's messages span lines; polebench errors are one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// MuJoCo's version as an integer (e.g. 222 for 2.2.2), from the linked library.
pub fn version() -> i32 {
    // SAFETY: a pure query of the library.
    unsafe { ffi::pb_version() }
}

/// The linked MuJoCo's version as text, e.g. "2.2.2".
pub fn version_string() -> String {
    // SAFETY: MuJoCo returns a static NUL-terminated string.
    unsafe { CStr::from_ptr(ffi::pb_version_string()) }.to_string_lossy().into_owned()
}

/// A compiled MuJoCo model. Freed on drop.
pub struct Model {
    ptr: NonNull<ffi::MjModel>,
}

// The model is immutable once loaded, and MuJoCo reads it concurrently from many mjData.
unsafe impl Send for Model {}
unsafe impl Sync for Model {}

impl Model {
    /// Compile a model from MJCF text; `what` names it in errors.
    pub fn from_xml_str(xml: &str, what: &str) -> Result<Model> {
        install_handlers();
        let text = CString::new(xml)
            .map_err(|_| Error::invalid("MuJoCo model", format!("{what}: contains a NUL byte")))?;
        let mut err = [0 as c_char; 1000];
        // SAFETY: valid NUL-terminated input and an error buffer of the stated length.
        let ptr = unsafe { ffi::pb_load_xml_string(text.as_ptr(), err.as_mut_ptr(), err.len() as i32) };
        Model::checked(ptr, &err, what)
    }

    /// Compile a model from an MJCF file.
    pub fn from_xml_file(path: &Path) -> Result<Model> {
        install_handlers();
        let what = path.display().to_string();
        let c = CString::new(what.as_str())
            .map_err(|_| Error::invalid("MuJoCo model path", format!("{what}: contains a NUL byte")))?;
        let mut err = [0 as c_char; 1000];
        // SAFETY: as in `from_xml_str`.
        let ptr = unsafe { ffi::pb_load_xml_file(c.as_ptr(), err.as_mut_ptr(), err.len() as i32) };
        Model::checked(ptr, &err, &what)
    }

    /// The cart-pole model compiled into the crate.
    pub fn cartpole() -> Result<Model> {
        Model::from_xml_str(CARTPOLE_XML, "tests/fixtures/cartpole_mj.xml (built in)")
    }

    fn checked(ptr: *mut ffi::MjModel, err: &[c_char], what: &str) -> Result<Model> {
        match NonNull::new(ptr) {
            Some(ptr) => Ok(Model { ptr }),
            None => {
                // SAFETY: MuJoCo writes a NUL-terminated message into the buffer; the buffer was
                // zeroed, so it is terminated even if MuJoCo wrote nothing.
                let msg = unsafe { CStr::from_ptr(err.as_ptr()) }.to_string_lossy().into_owned();
                Err(Error::invalid("MuJoCo model", format!("{what}: {}", one_line(&msg))))
            }
        }
    }

    /// Number of generalised coordinates.
    pub fn nq(&self) -> usize {
        // SAFETY: live model.
        unsafe { ffi::pb_nq(self.ptr.as_ptr()) as usize }
    }
    /// Number of degrees of freedom.
    pub fn nv(&self) -> usize {
        // SAFETY: live model.
        unsafe { ffi::pb_nv(self.ptr.as_ptr()) as usize }
    }
    /// Number of actuators.
    pub fn nu(&self) -> usize {
        // SAFETY: live model.
        unsafe { ffi::pb_nu(self.ptr.as_ptr()) as usize }
    }
    /// The simulation time step, s.
    pub fn timestep(&self) -> f64 {
        // SAFETY: live model.
        unsafe { ffi::pb_timestep(self.ptr.as_ptr()) }
    }
}

impl Drop for Model {
    fn drop(&mut self) {
        // SAFETY: the pointer came from mj_loadXML and every Data borrowing it has been dropped.
        unsafe { ffi::pb_delete_model(self.ptr.as_ptr()) }
    }
}

/// Simulation state for one [`Model`]; cannot outlive it. Freed on drop.
pub struct Data<'m> {
    ptr: NonNull<ffi::MjData>,
    model: &'m Model,
    /// Warning counters as of the last check, so a new warning is noticed even though MuJoCo
    /// only prints the first of each kind.
    warnings_seen: Vec<i32>,
    _not_sync: PhantomData<*mut ()>,
}

// One Data is used by one thread at a time; it may move between threads.
unsafe impl Send for Data<'_> {}

impl<'m> Data<'m> {
    /// Fresh data (MuJoCo's default state) for `model`.
    pub fn new(model: &'m Model) -> Result<Data<'m>> {
        // SAFETY: live model.
        let ptr = unsafe { ffi::pb_make_data(model.ptr.as_ptr()) };
        let ptr =
            NonNull::new(ptr).ok_or_else(|| Error::Numerical("MuJoCo could not allocate mjData".into()))?;
        // SAFETY: a pure query.
        let n = unsafe { ffi::pb_nwarning() } as usize;
        Ok(Data { ptr, model, warnings_seen: vec![0; n], _not_sync: PhantomData })
    }

    /// The model this data belongs to.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    fn slice(&self, ptr: *mut f64, len: usize) -> &[f64] {
        // SAFETY: MuJoCo allocates these arrays with exactly `len` entries for the data's
        // lifetime; the borrow of `self` keeps them alive and unaliased by mutation.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }

    fn slice_mut(&mut self, ptr: *mut f64, len: usize) -> &mut [f64] {
        // SAFETY: as in `slice`, with the exclusive borrow of `self`.
        unsafe { std::slice::from_raw_parts_mut(ptr, len) }
    }

    /// Generalised positions (`nq`).
    pub fn qpos(&self) -> &[f64] {
        // SAFETY: live data.
        self.slice(unsafe { ffi::pb_qpos(self.ptr.as_ptr()) }, self.model.nq())
    }
    /// Generalised positions, writable.
    pub fn qpos_mut(&mut self) -> &mut [f64] {
        let n = self.model.nq();
        // SAFETY: live data.
        self.slice_mut(unsafe { ffi::pb_qpos(self.ptr.as_ptr()) }, n)
    }
    /// Generalised velocities (`nv`).
    pub fn qvel(&self) -> &[f64] {
        // SAFETY: live data.
        self.slice(unsafe { ffi::pb_qvel(self.ptr.as_ptr()) }, self.model.nv())
    }
    /// Generalised velocities, writable.
    pub fn qvel_mut(&mut self) -> &mut [f64] {
        let n = self.model.nv();
        // SAFETY: live data.
        self.slice_mut(unsafe { ffi::pb_qvel(self.ptr.as_ptr()) }, n)
    }
    /// Generalised accelerations (`nv`), as computed by the last forward pass.
    pub fn qacc(&self) -> &[f64] {
        // SAFETY: live data.
        self.slice(unsafe { ffi::pb_qacc(self.ptr.as_ptr()) }, self.model.nv())
    }
    /// Actuator controls (`nu`).
    pub fn ctrl(&self) -> &[f64] {
        // SAFETY: live data.
        self.slice(unsafe { ffi::pb_ctrl(self.ptr.as_ptr()) }, self.model.nu())
    }
    /// Actuator controls, writable.
    pub fn ctrl_mut(&mut self) -> &mut [f64] {
        let n = self.model.nu();
        // SAFETY: live data.
        self.slice_mut(unsafe { ffi::pb_ctrl(self.ptr.as_ptr()) }, n)
    }
    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        // SAFETY: live data.
        unsafe { ffi::pb_time(self.ptr.as_ptr()) }
    }
    /// `(potential, kinetic)` energy from the last forward pass (the model must enable the
    /// `energy` flag, as the cart-pole model does).
    pub fn energy(&self) -> (f64, f64) {
        // SAFETY: live data; indices 0 and 1 exist.
        unsafe { (ffi::pb_energy(self.ptr.as_ptr(), 0), ffi::pb_energy(self.ptr.as_ptr(), 1)) }
    }

    /// `mj_forward`: accelerations (and energy) for the current state, no time advance.
    pub fn forward(&mut self) -> Result<()> {
        // SAFETY: live model and data.
        unsafe { ffi::pb_forward(self.model.ptr.as_ptr(), self.ptr.as_ptr()) };
        self.check("mj_forward")
    }

    /// `mj_step`: one time step with the model's integrator.
    pub fn step(&mut self) -> Result<()> {
        // SAFETY: live model and data.
        unsafe { ffi::pb_step(self.model.ptr.as_ptr(), self.ptr.as_ptr()) };
        self.check("mj_step")
    }

    /// Fail on any warning raised since the last check (MuJoCo resets the state on bad numbers
    /// and carries on; we refuse to), then on any non-finite state or control.
    fn check(&mut self, call: &str) -> Result<()> {
        let mut raised = Vec::new();
        for i in 0..self.warnings_seen.len() {
            // SAFETY: i < mjNWARNING.
            let (number, info) = unsafe {
                (
                    ffi::pb_warning_number(self.ptr.as_ptr(), i as i32),
                    ffi::pb_warning_lastinfo(self.ptr.as_ptr(), i as i32),
                )
            };
            if number != self.warnings_seen[i] {
                self.warnings_seen[i] = number;
                // SAFETY: the shim returns static NUL-terminated names.
                let name = unsafe { CStr::from_ptr(ffi::pb_warning_name(i as i32)) }.to_string_lossy();
                raised.push(format!("'{name}' (index {info})"));
            }
        }
        if !raised.is_empty() {
            // SAFETY: the shim's buffer is NUL-terminated (zero-initialised, snprintf).
            let text = unsafe { CStr::from_ptr(ffi::pb_last_warning_text()) }.to_string_lossy().into_owned();
            return Err(Error::Numerical(format!(
                "MuJoCo warning {} in {call} at t = {:.4} s (MuJoCo would reset and carry on; polebench stops): {}",
                raised.join(", "),
                self.time(),
                one_line(&text)
            )));
        }
        for (arr, v) in
            [("qpos", self.qpos()), ("qvel", self.qvel()), ("qacc", self.qacc()), ("ctrl", self.ctrl())]
        {
            if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::Numerical(format!(
                    "non-finite {arr}[{j}] = {} after {call} at t = {:.4} s",
                    v[j],
                    self.time()
                )));
            }
        }
        Ok(())
    }
}

impl Drop for Data<'_> {
    fn drop(&mut self) {
        // SAFETY: the pointer came from mj_makeData and is freed once.
        unsafe { ffi::pb_delete_data(self.ptr.as_ptr()) }
    }
}
