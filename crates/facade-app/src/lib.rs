//! facade-app: the Facade editor and the `facade` command-line tool.

pub mod accuracy;
pub mod cli;
mod cmd_bench;
mod cmd_build;
mod cmd_demo;
mod cmd_doc;
mod cmd_edit;
mod cmd_export;
mod cmd_rectify;
mod cmd_render;
mod cmd_resize;
mod cmd_rules;
mod cmd_split;
pub mod editor;
pub mod fidelity;
pub mod fuzz;
pub mod logging;
pub mod photo;
pub mod rules_service;
pub mod sample;
pub mod scenes;
pub mod service;
