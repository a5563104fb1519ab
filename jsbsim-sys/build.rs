//! Builds JSBSim 1.3.3 from its source distribution, our C shim around it,
//! and the Rust bindings of the shim header.
//!
//! Where things come from, in order (every variable has `rerun-if-env-changed`):
//!
//! | what | override | default |
//! |---|---|---|
//! | JSBSim source + data | `JSBSIM_SOURCE_DIR`: an unpacked sdist (with `src/`, `aircraft/`) | `pip download` of the pinned sdist, checked against its SHA-256, unpacked in the cache |
//! | the sdist file | `JSBSIM_SDIST`: a path to `jsbsim-1.3.3.tar.gz` | as above |
//! | `libJSBSim.a` | `JSBSIM_LIB_DIR`: a directory holding a prebuilt static `libJSBSim.a` (headers still come from the source) | compiled here with the `cc` crate (no CMake needed), kept in the cache |
//! | libclang for bindgen | `LIBCLANG_PATH` | a system libclang if one is found, else the pinned `libclang` wheel from PyPI, checked and unpacked in the cache |
//! | the cache | `JSBSIM_SYS_CACHE_DIR` | `$XDG_CACHE_HOME/jsbsim-sys` or `$HOME/.cache/jsbsim-sys` |
//! | Python for `pip` | `JSBSIM_SYS_PYTHON` | `python3` |
//!
//! `JSBSIM_SYS_NO_CACHE=1` keeps everything (download, unpacked source and
//! the compiled library) under `OUT_DIR` instead. Nothing is ever written into
//! the source tree. The data directory (aircraft, engines, systems, scripts) is
//! exported to dependents as `DEP_JSBSIM_ROOT` and to this crate as
//! `JSBSIM_SYS_ROOT_DIR`.

use sha2::{Digest, Sha256};
use std::env;
use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The pinned JSBSim release.
const JSBSIM_VERSION: &str = "1.3.3";
/// SHA-256 of `jsbsim-1.3.3.tar.gz`, the source distribution.
const JSBSIM_SDIST_SHA256: &str =
    "7b2b1f5dc3728f9c5fd98dc95da23c0b12fc31306142373f6d612ebf1a49f899";
/// The pinned libclang wheel used when the machine has no libclang.
const LIBCLANG_WHEEL_VERSION: &str = "18.1.1";
const LIBCLANG_WHEEL_FILE: &str = "libclang-18.1.1-py2.py3-none-manylinux2010_x86_64.whl";
const LIBCLANG_WHEEL_SHA256: &str =
    "c533091d8a3bbf7460a00cb6c1a71da93bffe148f172c7d03b1c31fbf8aa2a0b";

/// JSBSim's C++ sources (as its CMakeLists list them for `libJSBSim`),
/// relative to `src/`.
const CXX_SOURCES: &[&str] = &[
    "FGFDMExec.cpp",
    "FGJSBBase.cpp",
    "initialization/FGInitialCondition.cpp",
    "initialization/FGTrim.cpp",
    "initialization/FGTrimAxis.cpp",
    "initialization/FGLinearization.cpp",
    "input_output/FGGroundCallback.cpp",
    "input_output/FGPropertyManager.cpp",
    "input_output/FGScript.cpp",
    "input_output/FGXMLElement.cpp",
    "input_output/FGXMLParse.cpp",
    "input_output/FGfdmSocket.cpp",
    "input_output/FGXMLFileRead.cpp",
    "input_output/FGOutputType.cpp",
    "input_output/FGOutputFG.cpp",
    "input_output/FGOutputSocket.cpp",
    "input_output/FGOutputFile.cpp",
    "input_output/FGOutputTextFile.cpp",
    "input_output/FGPropertyReader.cpp",
    "input_output/FGModelLoader.cpp",
    "input_output/FGInputType.cpp",
    "input_output/FGInputSocket.cpp",
    "input_output/FGUDPInputSocket.cpp",
    "input_output/string_utilities.cpp",
    "input_output/FGLog.cpp",
    "math/FGColumnVector3.cpp",
    "math/FGFunction.cpp",
    "math/FGLocation.cpp",
    "math/FGMatrix33.cpp",
    "math/FGPropertyValue.cpp",
    "math/FGQuaternion.cpp",
    "math/FGRealValue.cpp",
    "math/FGTable.cpp",
    "math/FGCondition.cpp",
    "math/FGRungeKutta.cpp",
    "math/FGModelFunctions.cpp",
    "math/FGTemplateFunc.cpp",
    "math/FGStateSpace.cpp",
    "models/FGAerodynamics.cpp",
    "models/FGAircraft.cpp",
    "models/FGAtmosphere.cpp",
    "models/FGAuxiliary.cpp",
    "models/FGFCS.cpp",
    "models/FGSurface.cpp",
    "models/FGGroundReactions.cpp",
    "models/FGInertial.cpp",
    "models/FGLGear.cpp",
    "models/FGMassBalance.cpp",
    "models/FGModel.cpp",
    "models/FGOutput.cpp",
    "models/FGPropagate.cpp",
    "models/FGPropulsion.cpp",
    "models/FGInput.cpp",
    "models/FGExternalReactions.cpp",
    "models/FGExternalForce.cpp",
    "models/FGBuoyantForces.cpp",
    "models/FGGasCell.cpp",
    "models/FGAccelerations.cpp",
    "models/atmosphere/FGMSIS.cpp",
    "models/atmosphere/FGMars.cpp",
    "models/atmosphere/FGStandardAtmosphere.cpp",
    "models/atmosphere/FGWinds.cpp",
    "models/propulsion/FGElectric.cpp",
    "models/propulsion/FGEngine.cpp",
    "models/propulsion/FGForce.cpp",
    "models/propulsion/FGNozzle.cpp",
    "models/propulsion/FGPiston.cpp",
    "models/propulsion/FGPropeller.cpp",
    "models/propulsion/FGRocket.cpp",
    "models/propulsion/FGTank.cpp",
    "models/propulsion/FGThruster.cpp",
    "models/propulsion/FGTurbine.cpp",
    "models/propulsion/FGTurboProp.cpp",
    "models/propulsion/FGTransmission.cpp",
    "models/propulsion/FGRotor.cpp",
    "models/propulsion/FGBrushLessDCMotor.cpp",
    "models/flight_control/FGDeadBand.cpp",
    "models/flight_control/FGFCSComponent.cpp",
    "models/flight_control/FGFilter.cpp",
    "models/flight_control/FGGain.cpp",
    "models/flight_control/FGKinemat.cpp",
    "models/flight_control/FGSummer.cpp",
    "models/flight_control/FGSwitch.cpp",
    "models/flight_control/FGFCSFunction.cpp",
    "models/flight_control/FGSensor.cpp",
    "models/flight_control/FGPID.cpp",
    "models/flight_control/FGActuator.cpp",
    "models/flight_control/FGAccelerometer.cpp",
    "models/flight_control/FGGyro.cpp",
    "models/flight_control/FGMagnetometer.cpp",
    "models/flight_control/FGAngles.cpp",
    "models/flight_control/FGWaypoint.cpp",
    "models/flight_control/FGDistributor.cpp",
    "models/flight_control/FGLinearActuator.cpp",
    "simgear/magvar/coremag.cxx",
    "simgear/xml/easyxml.cxx",
    "simgear/misc/sg_path.cxx",
    "simgear/misc/strutils.cxx",
    "simgear/io/iostreams/sgstream.cxx",
    "simgear/props/props.cxx",
    "GeographicLib/Geodesic.cpp",
    "GeographicLib/GeodesicLine.cpp",
    "GeographicLib/Math.cpp",
];

/// JSBSim's C sources: the bundled Expat and the MSIS atmosphere.
const C_SOURCES: &[&str] = &[
    "simgear/xml/xmlparse.c",
    "simgear/xml/xmltok.c",
    "simgear/xml/xmlrole.c",
    "models/atmosphere/MSIS/nrlmsise-00.c",
    "models/atmosphere/MSIS/nrlmsise-00_data.c",
];

const ENV_VARS: &[&str] = &[
    "JSBSIM_SOURCE_DIR",
    "JSBSIM_SDIST",
    "JSBSIM_LIB_DIR",
    "JSBSIM_SYS_CACHE_DIR",
    "JSBSIM_SYS_NO_CACHE",
    "JSBSIM_SYS_PYTHON",
    "LIBCLANG_PATH",
    "XDG_CACHE_HOME",
    "HOME",
    "CXX",
    "CC",
];

type Result<T> = std::result::Result<T, String>;

fn main() {
    if let Err(e) = run() {
        // A build script reports failure by exiting non-zero; say why first.
        eprintln!("jsbsim-sys build failed: {e}");
        println!("cargo:warning=jsbsim-sys: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<()> {
    for var in ENV_VARS {
        println!("cargo:rerun-if-env-changed={var}");
    }
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=shim/jsbsim_shim.h");
    println!("cargo:rerun-if-changed=shim/jsbsim_shim.cpp");

    let out_dir = PathBuf::from(env::var("OUT_DIR").map_err(|e| format!("OUT_DIR: {e}"))?);
    let cache = cache_dir(&out_dir)?;

    let root = jsbsim_root(&cache, &out_dir)?;
    let src = root.join("src");
    if !src.join("FGFDMExec.h").is_file() {
        return Err(format!(
            "{} does not look like a JSBSim source tree (no src/FGFDMExec.h)",
            root.display()
        ));
    }

    // The shim first: it references JSBSim, so it must precede it on the
    // link line.
    build_shim(&src)?;
    match env::var_os("JSBSIM_LIB_DIR") {
        Some(dir) => {
            let dir = PathBuf::from(dir);
            if !dir.join("libJSBSim.a").is_file() {
                return Err(format!(
                    "JSBSIM_LIB_DIR={} holds no libJSBSim.a",
                    dir.display()
                ));
            }
            println!("cargo:rustc-link-search=native={}", dir.display());
            println!("cargo:rustc-link-lib=static=JSBSim");
        }
        None => {
            let lib_dir = build_jsbsim(&src, &cache, &out_dir)?;
            println!("cargo:rustc-link-search=native={}", lib_dir.display());
            println!("cargo:rustc-link-lib=static=jsbsim");
        }
    }

    generate_bindings(&cache, &out_dir)?;

    println!("cargo:rustc-link-lib=dylib=stdc++");
    println!("cargo:rustc-link-lib=dylib=m");
    println!("cargo:root={}", root.display());
    println!("cargo:rustc-env=JSBSIM_SYS_ROOT_DIR={}", root.display());
    println!("cargo:rustc-env=JSBSIM_SYS_VERSION={JSBSIM_VERSION}");
    Ok(())
}

/// The directory that keeps downloads and the compiled library between builds.
fn cache_dir(out_dir: &Path) -> Result<PathBuf> {
    let dir = if env::var_os("JSBSIM_SYS_NO_CACHE").is_some_and(|v| v != "0") {
        out_dir.join("cache")
    } else if let Some(d) = env::var_os("JSBSIM_SYS_CACHE_DIR") {
        PathBuf::from(d)
    } else if let Some(d) = env::var_os("XDG_CACHE_HOME") {
        PathBuf::from(d).join("jsbsim-sys")
    } else if let Some(h) = env::var_os("HOME") {
        PathBuf::from(h).join(".cache").join("jsbsim-sys")
    } else {
        out_dir.join("cache")
    };
    fs::create_dir_all(&dir).map_err(|e| format!("creating cache {}: {e}", dir.display()))?;
    Ok(dir)
}

/// The unpacked JSBSim source distribution (source code and data).
fn jsbsim_root(cache: &Path, out_dir: &Path) -> Result<PathBuf> {
    if let Some(dir) = env::var_os("JSBSIM_SOURCE_DIR") {
        let dir = PathBuf::from(dir);
        if !dir.is_dir() {
            return Err(format!(
                "JSBSIM_SOURCE_DIR={} is not a directory",
                dir.display()
            ));
        }
        return Ok(dir);
    }
    let unpacked = cache.join(format!(
        "jsbsim-{JSBSIM_VERSION}-{}",
        &JSBSIM_SDIST_SHA256[..12]
    ));
    let root = unpacked.join(format!("jsbsim-{JSBSIM_VERSION}"));
    if root.join("src").join("FGFDMExec.h").is_file() {
        return Ok(root);
    }
    let sdist = match env::var_os("JSBSIM_SDIST") {
        Some(p) => PathBuf::from(p),
        None => download_sdist(cache, out_dir)?,
    };
    verify_sha256(&sdist, JSBSIM_SDIST_SHA256)?;
    // Unpack beside the final place, then rename: a concurrent build never
    // sees a half-written tree.
    let tmp = cache.join(format!(".unpack-{}", std::process::id()));
    let _ = fs::remove_dir_all(&tmp);
    fs::create_dir_all(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let file = fs::File::open(&sdist).map_err(|e| format!("{}: {e}", sdist.display()))?;
    tar::Archive::new(flate2::read::GzDecoder::new(file))
        .unpack(&tmp)
        .map_err(|e| format!("unpacking {}: {e}", sdist.display()))?;
    match fs::rename(&tmp, &unpacked) {
        Ok(()) => {}
        Err(_) if root.join("src").join("FGFDMExec.h").is_file() => {
            let _ = fs::remove_dir_all(&tmp);
        }
        Err(e) => {
            return Err(format!(
                "moving the unpacked source into {}: {e}",
                unpacked.display()
            ))
        }
    }
    Ok(root)
}

/// Fetches the pinned sdist with pip into the cache and returns its path.
fn download_sdist(cache: &Path, out_dir: &Path) -> Result<PathBuf> {
    let file = cache.join(format!("jsbsim-{JSBSIM_VERSION}.tar.gz"));
    if file.is_file() && verify_sha256(&file, JSBSIM_SDIST_SHA256).is_ok() {
        return Ok(file);
    }
    let dl = out_dir.join("pip-download");
    let _ = fs::remove_dir_all(&dl);
    pip(&[
        "download",
        "--no-deps",
        "--no-binary",
        "jsbsim",
        &format!("jsbsim=={JSBSIM_VERSION}"),
        "-d",
        dl.to_str().ok_or("non-UTF-8 OUT_DIR")?,
    ])?;
    let got = dl.join(format!("jsbsim-{JSBSIM_VERSION}.tar.gz"));
    verify_sha256(&got, JSBSIM_SDIST_SHA256)?;
    copy_atomically(&got, &file)?;
    Ok(file)
}

fn pip(args: &[&str]) -> Result<()> {
    let python = env::var("JSBSIM_SYS_PYTHON").unwrap_or_else(|_| "python3".into());
    let status = Command::new(&python)
        .args(["-m", "pip"])
        .args(args)
        .arg("--disable-pip-version-check")
        .arg("--quiet")
        .status()
        .map_err(|e| {
            format!("running `{python} -m pip` (set JSBSIM_SYS_PYTHON or JSBSIM_SOURCE_DIR): {e}")
        })?;
    if !status.success() {
        return Err(format!(
            "`{python} -m pip {}` failed ({status}); to build offline set JSBSIM_SOURCE_DIR \
             to an unpacked jsbsim-{JSBSIM_VERSION} source distribution",
            args.join(" ")
        ));
    }
    Ok(())
}

fn verify_sha256(path: &Path, want: &str) -> Result<()> {
    let mut f = fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f
            .read(&mut buf)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    let got: String = hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    if got != want {
        return Err(format!(
            "{}: SHA-256 is {got}, expected {want}: refusing to use it",
            path.display()
        ));
    }
    Ok(())
}

fn copy_atomically(from: &Path, to: &Path) -> Result<()> {
    let tmp = to.with_extension(format!("tmp{}", std::process::id()));
    fs::copy(from, &tmp).map_err(|e| format!("copying to {}: {e}", tmp.display()))?;
    fs::rename(&tmp, to).map_err(|e| format!("moving to {}: {e}", to.display()))?;
    Ok(())
}

fn compiler_version(tool: &cc::Tool) -> String {
    Command::new(tool.path())
        .arg("--version")
        .output()
        .map(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .next()
                .unwrap_or("")
                .to_string()
        })
        .unwrap_or_default()
}

/// Compiles JSBSim into `libjsbsim.a` and returns the directory holding it.
///
/// The library is always optimised (`-O2`, no debug info) whatever the
/// Cargo profile: a debug JSBSim would make every test flight many times
/// slower. It is kept in the cache under a key made of the version, the
/// compiler and the flags, so a new target directory does not rebuild it.
fn build_jsbsim(src: &Path, cache: &Path, out_dir: &Path) -> Result<PathBuf> {
    let mut cxx = cc::Build::new();
    cxx.cpp(true)
        .std("c++17")
        .opt_level(2)
        .debug(false)
        .warnings(false)
        .flag_if_supported("-w")
        .include(src)
        .define(
            "JSBSIM_VERSION",
            Some(format!("\"{JSBSIM_VERSION}\"").as_str()),
        );
    let mut c = cc::Build::new();
    c.opt_level(2)
        .debug(false)
        .warnings(false)
        .flag_if_supported("-w")
        .include(src)
        .include(src.join("simgear/xml"));

    let key = {
        let mut h = Sha256::new();
        h.update(JSBSIM_VERSION);
        h.update(JSBSIM_SDIST_SHA256);
        h.update(env::var("TARGET").unwrap_or_default());
        for tool in [cxx.get_compiler(), c.get_compiler()] {
            h.update(tool.path().to_string_lossy().as_bytes());
            h.update(compiler_version(&tool));
            for arg in tool.args() {
                h.update(arg.to_string_lossy().as_bytes());
            }
        }
        h.update(src.to_string_lossy().as_bytes());
        let d: String = h
            .finalize()
            .iter()
            .take(8)
            .map(|b| format!("{b:02x}"))
            .collect();
        d
    };
    let cached_dir = cache.join(format!("lib-{JSBSIM_VERSION}-{key}"));
    let cached_lib = cached_dir.join("libjsbsim.a");
    if cached_lib.is_file() {
        return Ok(cached_dir);
    }

    let obj_dir = out_dir.join("jsbsim-obj");
    fs::create_dir_all(&obj_dir).map_err(|e| format!("{}: {e}", obj_dir.display()))?;
    for f in C_SOURCES {
        c.file(src.join(f));
    }
    let c_objects = c.out_dir(&obj_dir).compile_intermediates();
    for f in CXX_SOURCES {
        cxx.file(src.join(f));
    }
    cxx.objects(&c_objects)
        .out_dir(&obj_dir)
        .cargo_metadata(false)
        .compile("jsbsim");

    let built = obj_dir.join("libjsbsim.a");
    fs::create_dir_all(&cached_dir).map_err(|e| format!("{}: {e}", cached_dir.display()))?;
    copy_atomically(&built, &cached_lib)?;
    Ok(cached_dir)
}

/// Compiles the C shim (always here, into `OUT_DIR`: it is small).
fn build_shim(src: &Path) -> Result<()> {
    // JSBSim's headers as system headers: warnings stay on for our code only.
    cc::Build::new()
        .cpp(true)
        .std("c++17")
        .opt_level(2)
        .flag("-isystem")
        .flag(src.to_str().ok_or("non-UTF-8 source path")?)
        .include("shim")
        .define(
            "JSBSIM_VERSION",
            Some(format!("\"{JSBSIM_VERSION}\"").as_str()),
        )
        .flag_if_supported("-Wall")
        .file("shim/jsbsim_shim.cpp")
        .compile("jsbsim_shim");
    Ok(())
}

/// Runs bindgen on the shim header only.
fn generate_bindings(cache: &Path, out_dir: &Path) -> Result<()> {
    if env::var_os("LIBCLANG_PATH").is_none() && !system_libclang_exists() {
        let dir = fetch_libclang(cache, out_dir)?;
        // clang-sys reads LIBCLANG_PATH when bindgen first loads libclang,
        // which happens in this process below.
        env::set_var("LIBCLANG_PATH", &dir);
    }
    let bindings = bindgen::Builder::default()
        .header("shim/jsbsim_shim.h")
        .allowlist_function("jsb_.*")
        .allowlist_type("jsb_.*")
        .allowlist_var("JSB_.*")
        .opaque_type("jsb_fdm")
        .opaque_type("jsb_prop")
        .layout_tests(false)
        .generate_comments(true)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()))
        .generate()
        .map_err(|e| format!("bindgen on shim/jsbsim_shim.h: {e}"))?;
    bindings
        .write_to_file(out_dir.join("bindings.rs"))
        .map_err(|e| format!("writing bindings.rs: {e}"))
}

/// Whether a libclang shared library is where clang-sys looks for one.
fn system_libclang_exists() -> bool {
    let mut dirs: Vec<PathBuf> = vec![
        "/usr/lib".into(),
        "/usr/lib64".into(),
        "/usr/local/lib".into(),
        "/usr/lib/x86_64-linux-gnu".into(),
        "/usr/lib/aarch64-linux-gnu".into(),
    ];
    if let Ok(out) = Command::new("llvm-config").arg("--libdir").output() {
        let d = String::from_utf8_lossy(&out.stdout).trim().to_string();
        if !d.is_empty() {
            dirs.push(d.into());
        }
    }
    if let Ok(rd) = fs::read_dir("/usr/lib") {
        for e in rd.flatten() {
            if e.file_name().to_string_lossy().starts_with("llvm-") {
                dirs.push(e.path().join("lib"));
            }
        }
    }
    dirs.iter().any(|d| {
        fs::read_dir(d).is_ok_and(|rd| {
            rd.flatten().any(|e| {
                let n = e.file_name().to_string_lossy().to_string();
                is_libclang_name(&n)
            })
        })
    })
}

/// Whether a file name is libclang's (`libclang.so`, `libclang-14.so`,
/// `libclang.so.1`, `libclang-14.so.1`), not `libclang-cpp`'s.
fn is_libclang_name(n: &str) -> bool {
    let version_like = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit() || c == '.');
    let Some(rest) = n.strip_prefix("libclang") else {
        return false;
    };
    let Some(pos) = rest.find(".so") else {
        return false;
    };
    let (ver, tail) = (&rest[..pos], &rest[pos + 3..]);
    let ver_ok = ver.is_empty() || ver.strip_prefix('-').is_some_and(version_like);
    let tail_ok = tail.is_empty() || tail.strip_prefix('.').is_some_and(version_like);
    ver_ok && tail_ok
}

/// Fetches the pinned libclang wheel with pip and unpacks `libclang.so`
/// from it into the cache; returns the directory holding it.
fn fetch_libclang(cache: &Path, out_dir: &Path) -> Result<PathBuf> {
    let dir = cache.join(format!(
        "libclang-{LIBCLANG_WHEEL_VERSION}-{}",
        &LIBCLANG_WHEEL_SHA256[..12]
    ));
    let so = dir.join("libclang.so");
    if so.is_file() {
        return Ok(dir);
    }
    let dl = out_dir.join("pip-libclang");
    let _ = fs::remove_dir_all(&dl);
    pip(&[
        "download",
        "--no-deps",
        "--only-binary",
        ":all:",
        "--platform",
        "manylinux2010_x86_64",
        &format!("libclang=={LIBCLANG_WHEEL_VERSION}"),
        "-d",
        dl.to_str().ok_or("non-UTF-8 OUT_DIR")?,
    ])
    .map_err(|e| {
        format!("no libclang on this machine (set LIBCLANG_PATH), and fetching one failed: {e}")
    })?;
    let wheel = dl.join(LIBCLANG_WHEEL_FILE);
    verify_sha256(&wheel, LIBCLANG_WHEEL_SHA256)?;
    let f = fs::File::open(&wheel).map_err(|e| format!("{}: {e}", wheel.display()))?;
    let mut zip = zip::ZipArchive::new(f).map_err(|e| format!("{}: {e}", wheel.display()))?;
    let mut entry = zip
        .by_name(&format!(
            "libclang-{LIBCLANG_WHEEL_VERSION}.data/platlib/clang/native/libclang.so"
        ))
        .map_err(|e| format!("{}: no libclang.so inside: {e}", wheel.display()))?;
    fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let tmp = dir.join(format!(".libclang.so.{}", std::process::id()));
    {
        let mut out = fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        std::io::copy(&mut entry, &mut out).map_err(|e| format!("{}: {e}", tmp.display()))?;
        out.flush().map_err(|e| format!("{}: {e}", tmp.display()))?;
    }
    fs::rename(&tmp, &so).map_err(|e| format!("{}: {e}", so.display()))?;
    Ok(dir)
}
