// `forcescape export`: a run's store as CSV files in a folder, for tools that do not
// read HDF5. Numbers round-trip (io::format_double); missing values are empty cells.
//   series.csv           frame,index,time,file, then every per-frame series and signal
//   diagrams.csv         dim,birth,death,essential,frame,birth_cell,death_cell (diagram CSV
//                        with extra columns; frame = selected-frame index)
//   heatmap_dimD.csv     frame,<one column per frame of the window>: the W_q matrix
//   correlation_X__Y.csv lag,lag_seconds,r   (+ correlations.csv: one row per pair, its peak)
//   events.csv           event,start,end,peak,start_time,duration,size,peak_velocity,truncated
//   aligned_NAME.csv     offset,offset_seconds,mean,std,sem
//   inputs.csv           kind,name,file,crc32,bytes
//   run.toml, plan.txt   the run description and the plan
#pragma once
#include <string>
#include <vector>

namespace forcescape::pipeline {

// Returns the files written (sorted). Throws io::InputError when the store cannot be read.
std::vector<std::string> export_store_csv(const std::string& store_path, const std::string& out_dir);

}  // namespace forcescape::pipeline
