//! Raw FFI to the JSBSim flight dynamics library.
//!
//! JSBSim 1.3.3 is built from its source distribution by `build.rs` (see
//! there for the environment overrides) and reached through a small
//! `extern "C"` shim of ours (`shim/jsbsim_shim.h`), the only header bindgen
//! reads. Every function here is `unsafe` and C-shaped; the safe wrapper lives
//! in the `bridge` crate (`bridge::fdm`).
//!
//! The shim never lets a C++ exception cross into Rust: failures come back
//! as [`JSB_ERROR`] with the message in [`jsb_last_error`].

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]
#![allow(missing_docs, clippy::missing_safety_doc)]

include!(concat!(env!("OUT_DIR"), "/bindings.rs"));

use std::path::Path;

/// The JSBSim release this crate was built from (`"1.3.3"`).
pub const JSBSIM_VERSION: &str = env!("JSBSIM_SYS_VERSION");

/// The root of JSBSim's data set from the same source distribution: holds
/// `aircraft/`, `engine/`, `systems/` and `scripts/`.
///
/// It is the directory the build unpacked (or `JSBSIM_SOURCE_DIR`), fixed at
/// build time; dependents also get it as `DEP_JSBSIM_ROOT`.
pub fn data_dir() -> &'static Path {
    Path::new(env!("JSBSIM_SYS_ROOT_DIR"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    #[test]
    fn version_matches_the_pin() {
        let v = unsafe { CStr::from_ptr(jsb_version()) };
        assert_eq!(v.to_str().unwrap(), JSBSIM_VERSION);
    }

    #[test]
    fn data_dir_holds_the_data_set() {
        for sub in ["aircraft", "engine", "systems", "scripts"] {
            assert!(
                data_dir().join(sub).is_dir(),
                "{sub} missing under {}",
                data_dir().display()
            );
        }
        assert!(data_dir().join("aircraft/c172x/c172x.xml").is_file());
    }

    #[test]
    fn missing_property_is_an_error() {
        let root = std::ffi::CString::new(data_dir().to_str().unwrap()).unwrap();
        let mut fdm = std::ptr::null_mut();
        unsafe {
            assert_eq!(
                jsb_fdm_new(root.as_ptr(), std::ptr::null(), &mut fdm),
                JSB_OK as i32
            );
            let mut prop = std::ptr::null_mut();
            let name = c"no/such/property";
            assert_eq!(
                jsb_fdm_property(fdm, name.as_ptr(), &mut prop),
                JSB_ERROR as i32
            );
            let msg = CStr::from_ptr(jsb_last_error())
                .to_string_lossy()
                .into_owned();
            assert!(msg.contains("no/such/property"), "{msg}");
            jsb_fdm_free(fdm);
        }
    }
}
