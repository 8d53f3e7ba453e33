//! The paper's own raw results, shipped inside the program so that a clone with nothing beside
//! it can check its statistics and its reproduction against them.
//!
//! The four CSV files in `src/paper_results/` are the authors' published results, byte for
//! byte (UTF-8 with a byte-order mark, CRLF line ends): one file per algorithm with
//! `Experiment_Number,Episode,Reward,Total_Reward` (15 runs × 50 episodes, 1-based), and
//! `experiment_results.csv` with the 50 run-averaged episode scores per algorithm
//! (`Experiment_Name,Episode,Reward`) on which the paper's R script ran its ANOVA.

/// One of the paper's result files: its file name and its bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaperFile {
    pub name: &'static str,
    pub text: &'static str,
}

/// The 15 runs of AMPS, episode by episode.
pub const AMPS: PaperFile = PaperFile {
    name: "AMPS_results.csv",
    text: include_str!("paper_results/AMPS_results.csv"),
};

/// The 15 runs of Best Action, episode by episode.
pub const BEST_ACTION: PaperFile = PaperFile {
    name: "Best_Actions_Results.csv",
    text: include_str!("paper_results/Best_Actions_Results.csv"),
};

/// The 15 runs of Similarity, episode by episode.
pub const SIMILARITY: PaperFile = PaperFile {
    name: "Similarity_Results.csv",
    text: include_str!("paper_results/Similarity_Results.csv"),
};

/// The run-averaged episode scores of the three algorithms, as the paper's R script read them.
pub const EXPERIMENT: PaperFile = PaperFile {
    name: "experiment_results.csv",
    text: include_str!("paper_results/experiment_results.csv"),
};

/// Every shipped file, per-algorithm files first, in the paper's order.
pub const ALL: [PaperFile; 4] = [AMPS, BEST_ACTION, SIMILARITY, EXPERIMENT];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_files_are_the_published_bytes() {
        for file in ALL {
            assert!(
                file.text.starts_with('\u{feff}'),
                "{}: byte-order mark",
                file.name
            );
            assert!(file.text.contains("\r\n"), "{}: CRLF line ends", file.name);
        }
        let rows = |f: PaperFile| f.text.lines().count();
        assert_eq!(rows(AMPS), 751);
        assert_eq!(rows(EXPERIMENT), 151);
    }
}
