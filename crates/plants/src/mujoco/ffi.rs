//! Raw declarations of the accessor shim in `csrc/mj_shim.c`. Opaque pointers only: no MuJoCo
//! struct layout is mirrored in Rust, which is what keeps this working across MuJoCo releases.

use std::os::raw::{c_char, c_double, c_int};

/// MuJoCo's `mjModel`, never dereferenced on the Rust side.
#[repr(C)]
pub struct MjModel {
    _private: [u8; 0],
}

/// MuJoCo's `mjData`, never dereferenced on the Rust side.
#[repr(C)]
pub struct MjData {
    _private: [u8; 0],
}

extern "C" {
    pub fn pb_install_handlers();
    pub fn pb_last_warning_text() -> *const c_char;
    pub fn pb_version() -> c_int;
    pub fn pb_version_string() -> *const c_char;
    pub fn pb_warning_name(i: c_int) -> *const c_char;
    pub fn pb_load_xml_file(path: *const c_char, err: *mut c_char, err_len: c_int) -> *mut MjModel;
    pub fn pb_load_xml_string(xml: *const c_char, err: *mut c_char, err_len: c_int) -> *mut MjModel;
    pub fn pb_delete_model(m: *mut MjModel);
    pub fn pb_make_data(m: *const MjModel) -> *mut MjData;
    pub fn pb_delete_data(d: *mut MjData);
    pub fn pb_nq(m: *const MjModel) -> c_int;
    pub fn pb_nv(m: *const MjModel) -> c_int;
    pub fn pb_nu(m: *const MjModel) -> c_int;
    pub fn pb_timestep(m: *const MjModel) -> c_double;
    pub fn pb_qpos(d: *mut MjData) -> *mut c_double;
    pub fn pb_qvel(d: *mut MjData) -> *mut c_double;
    pub fn pb_qacc(d: *mut MjData) -> *mut c_double;
    pub fn pb_ctrl(d: *mut MjData) -> *mut c_double;
    pub fn pb_time(d: *const MjData) -> c_double;
    pub fn pb_energy(d: *const MjData, i: c_int) -> c_double;
    pub fn pb_nwarning() -> c_int;
    pub fn pb_warning_number(d: *const MjData, i: c_int) -> c_int;
    pub fn pb_warning_lastinfo(d: *const MjData, i: c_int) -> c_int;
    pub fn pb_forward(m: *const MjModel, d: *mut MjData);
    pub fn pb_step(m: *const MjModel, d: *mut MjData);
}
