//! The log panel: captured tracing events, filtered by level and by source.

use crate::logging::LogBuffer;

/// Filter state of the log panel.
#[derive(Clone, Debug)]
pub struct LogView {
    /// Most verbose level shown.
    pub level: tracing::Level,
    /// Only sources containing this text.
    pub source: String,
}

impl Default for LogView {
    fn default() -> Self {
        Self {
            level: tracing::Level::INFO,
            source: String::new(),
        }
    }
}

impl LogView {
    pub fn ui(&mut self, ui: &mut egui::Ui, buffer: &LogBuffer) {
        ui.horizontal(|ui| {
            ui.strong("Log");
            egui::ComboBox::from_label("Level")
                .selected_text(self.level.as_str())
                .show_ui(ui, |ui| {
                    use tracing::Level;
                    for l in [
                        Level::ERROR,
                        Level::WARN,
                        Level::INFO,
                        Level::DEBUG,
                        Level::TRACE,
                    ] {
                        ui.selectable_value(&mut self.level, l, l.as_str());
                    }
                });
            let label = ui.label("Source");
            ui.add(egui::TextEdit::singleline(&mut self.source).desired_width(160.0))
                .labelled_by(label.id);
        });
        let entries = buffer.snapshot();
        egui::ScrollArea::vertical()
            .stick_to_bottom(true)
            .auto_shrink([false, false])
            .show(ui, |ui| {
                for e in entries
                    .iter()
                    .filter(|e| e.level <= self.level && e.target.contains(self.source.as_str()))
                {
                    let color = match e.level {
                        tracing::Level::ERROR => egui::Color32::from_rgb(255, 90, 90),
                        tracing::Level::WARN => egui::Color32::from_rgb(255, 200, 80),
                        _ => ui.visuals().text_color(),
                    };
                    ui.colored_label(
                        color,
                        format!(
                            "{:8.2}s {:5} {}: {}",
                            e.time_s,
                            e.level.as_str(),
                            e.target,
                            e.message
                        ),
                    );
                }
            });
    }
}
