//! The packager: writes the .fmu, a zip archive with modelDescription.xml at its root and the
//! shared library under binaries/ (FMI 2.0 `binaries/linux64`, FMI 3.0
//! `binaries/x86_64-linux`), and finds or builds that library with cargo. The writer stores
//! (no compression): a few lines with the CRC-32 we already have, instead of a compression
//! dependency for a one-off archive.

use std::io;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use crate::crc32::crc32;

/// A file inside the archive.
pub struct Entry<'a> {
    pub name: String,
    pub data: &'a [u8],
    /// Unix permission bits.
    pub mode: u32,
}

// MS-DOS date of 1980-01-01 00:00: a fixed timestamp makes the archive reproducible.
const DOS_DATE: u16 = (1 << 5) | 1;
const DOS_TIME: u16 = 0;
const VERSION_NEEDED: u16 = 20;
// Made by Unix (3), so that the permission bits in the external attributes are read.
const VERSION_MADE_BY: u16 = (3 << 8) | 20;

fn u16le(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn u32le(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn size32(n: usize, what: &str) -> io::Result<u32> {
    u32::try_from(n).map_err(|_| io::Error::other(format!("{what} exceeds 4 GiB (no zip64 here)")))
}

/// The fields that the local header and the central directory share.
fn common_fields(out: &mut Vec<u8>, crc: u32, size: u32, name_len: u16) {
    u16le(out, VERSION_NEEDED);
    u16le(out, 0); // flags
    u16le(out, 0); // method: stored
    u16le(out, DOS_TIME);
    u16le(out, DOS_DATE);
    u32le(out, crc);
    u32le(out, size); // compressed
    u32le(out, size); // uncompressed
    u16le(out, name_len);
    u16le(out, 0); // extra field length
}

/// A stored (uncompressed) zip archive of `entries`.
pub fn zip_stored(entries: &[Entry]) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for e in entries {
        let offset = size32(out.len(), "archive")?;
        let (crc, size) = (crc32(e.data), size32(e.data.len(), &e.name)?);
        let name_len = u16::try_from(e.name.len()).map_err(|_| io::Error::other("file name too long"))?;
        u32le(&mut out, 0x0403_4b50);
        common_fields(&mut out, crc, size, name_len);
        out.extend_from_slice(e.name.as_bytes());
        out.extend_from_slice(e.data);

        u32le(&mut central, 0x0201_4b50);
        u16le(&mut central, VERSION_MADE_BY);
        common_fields(&mut central, crc, size, name_len);
        u16le(&mut central, 0); // comment length
        u16le(&mut central, 0); // disk number
        u16le(&mut central, 0); // internal attributes
        u32le(&mut central, (0o100000 | e.mode) << 16); // regular file with its mode
        u32le(&mut central, offset);
        central.extend_from_slice(e.name.as_bytes());
    }
    let count = u16::try_from(entries.len()).map_err(|_| io::Error::other("too many files"))?;
    let central_offset = size32(out.len(), "archive")?;
    let central_size = size32(central.len(), "central directory")?;
    out.extend_from_slice(&central);
    u32le(&mut out, 0x0605_4b50);
    u16le(&mut out, 0); // this disk
    u16le(&mut out, 0); // disk with the central directory
    u16le(&mut out, count);
    u16le(&mut out, count);
    u32le(&mut out, central_size);
    u32le(&mut out, central_offset);
    u16le(&mut out, 0); // comment length
    Ok(out)
}

/// Where an FMI version looks for the Linux x86-64 binary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    /// FMI 2.0: `binaries/linux64`.
    Fmi2Linux64,
    /// FMI 3.0: `binaries/x86_64-linux`.
    Fmi3X86_64Linux,
}

impl Platform {
    pub fn directory(self) -> &'static str {
        match self {
            Platform::Fmi2Linux64 => "binaries/linux64",
            Platform::Fmi3X86_64Linux => "binaries/x86_64-linux",
        }
    }
}

/// What goes into one .fmu.
pub struct Fmu<'a> {
    pub model_identifier: &'a str,
    /// The model description the library was built from (its build.rs generated the variable
    /// table from the same file), so the archive and the binary cannot disagree.
    pub model_description: &'a str,
    /// The library, under each platform directory that an FMI version it exports reads
    /// (one binary may serve FMI 2.0 and FMI 3.0 side by side).
    pub platforms: &'a [Platform],
}

impl Fmu<'_> {
    /// Writes the archive `fmu` with the shared library at `library`.
    pub fn write(&self, library: &Path, fmu: &Path) -> io::Result<()> {
        let binary = std::fs::read(library)
            .map_err(|e| io::Error::new(e.kind(), format!("cannot read the FMU library {}: {e}", library.display())))?;
        let mut entries =
            vec![Entry { name: "modelDescription.xml".into(), data: self.model_description.as_bytes(), mode: 0o644 }];
        for platform in self.platforms {
            let name = format!("{}/{}.so", platform.directory(), self.model_identifier);
            entries.push(Entry { name, data: &binary, mode: 0o755 });
        }
        if let Some(dir) = fmu.parent() {
            std::fs::create_dir_all(dir)?;
        }
        // Written beside and renamed, so that a reader never sees half an archive.
        let partial = fmu.with_extension("fmu.partial");
        std::fs::write(&partial, zip_stored(&entries)?)?;
        std::fs::rename(&partial, fmu)
    }

    /// The library of this FMU in a cargo profile directory (`target/<profile>`).
    pub fn library_in(&self, profile_dir: &Path) -> PathBuf {
        profile_dir.join(format!("lib{}.so", self.model_identifier))
    }

    /// `cargo run -p <package>`: writes `target/fmu/<modelIdentifier>.fmu` and prints its path
    /// (see [`package_all`]).
    pub fn package_main(&self, package: &str) -> ExitCode {
        package_all(package, &[(self, &format!("{}.fmu", self.model_identifier))])
    }
}

/// `cargo run -p <package>` for the archives of one library: cargo builds a package's cdylib
/// together with its binary, into the same directory; should it be missing, it is built here.
/// Writes each archive to target/fmu/<path> and prints the paths.
pub fn package_all(package: &str, archives: &[(&Fmu, &str)]) -> ExitCode {
    let run = || -> Result<(), String> {
        let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
        let profile_dir = exe.parent().ok_or("the executable has no directory")?;
        let target_dir = profile_dir.parent().ok_or("the executable is not inside a cargo target directory")?;
        for (fmu, path) in archives {
            let library = fmu.library_in(profile_dir);
            if !library.exists() {
                build_cdylib(package, profile_dir, false)?;
            }
            let archive = target_dir.join("fmu").join(path);
            fmu.write(&library, &archive).map_err(|e| format!("cannot write {}: {e}", archive.display()))?;
            println!("{}", archive.display());
        }
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{package}: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Builds the cdylib of `package` for the profile of `profile_dir` (target/release or
/// target/debug). Tests call it too: `cargo test` links them against the rlib and leaves an
/// older cdylib in place; cargo's lock is free while tests run.
pub fn build_cdylib(package: &str, profile_dir: &Path, quiet: bool) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut command = Command::new(cargo);
    command.args(["build", "-p", package, "--lib"]);
    if quiet {
        command.arg("-q");
    }
    if profile_dir.file_name().is_some_and(|d| d == "release") {
        command.arg("--release");
    }
    let status = command.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    status.success().then_some(()).ok_or_else(|| format!("cargo build -p {package} --lib failed ({status})"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names in the central directory of a stored zip (each entry's header is 46 bytes,
    /// the name's length at offset 28).
    fn names(zip: &[u8]) -> Vec<String> {
        let mut names = Vec::new();
        let mut at = 0;
        while let Some(found) = zip[at..].windows(4).position(|w| w == 0x0201_4b50u32.to_le_bytes()) {
            let header = at + found;
            let len = u16::from_le_bytes([zip[header + 28], zip[header + 29]]) as usize;
            names.push(String::from_utf8(zip[header + 46..header + 46 + len].to_vec()).unwrap());
            at = header + 46 + len;
        }
        names
    }

    #[test]
    fn the_library_goes_under_every_platform_directory_of_the_fmi_versions_it_serves() {
        let dir = std::env::temp_dir().join(format!("fmi-export-package-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let library = dir.join("libTest.so");
        std::fs::write(&library, b"not really a library").unwrap();
        let fmu = Fmu {
            model_identifier: "Test",
            model_description: "<fmiModelDescription/>",
            platforms: &[Platform::Fmi2Linux64, Platform::Fmi3X86_64Linux],
        };
        let archive = dir.join("Test.fmu");
        fmu.write(&library, &archive).unwrap();
        let zip = std::fs::read(&archive).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(names(&zip), ["modelDescription.xml", "binaries/linux64/Test.so", "binaries/x86_64-linux/Test.so"]);
        assert!(zip.windows(20).any(|w| w == b"not really a library"), "the library is stored as it is");
    }
}
