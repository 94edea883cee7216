//! facade-app: the Facade editor and the `facade` command-line tool.

pub mod cli;
mod cmd_doc;
pub mod photo;
