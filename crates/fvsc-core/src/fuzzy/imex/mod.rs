//! Interchange (std only): the named [`System`](system::System) behind every importer and
//! exporter, MATLAB `.fis` ([`fis`]), IEC 61131-7 FCL ([`fcl`]), and the one table of operator
//! names per vocabulary ([`names`]) they all read and write through.

pub mod fcl;
pub mod fis;
pub mod names;
pub mod system;
