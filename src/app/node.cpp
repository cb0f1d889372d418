#include "app/node.h"

#include <stdexcept>

namespace setmpi {
void Node::Dispatch(std::vector<char> m) {
    const MsgHeader& h = HeaderOf(m);
    auto need = [&](bool role, const char* what) {
        if (!role) {
            throw std::runtime_error(std::string("a message of type '") + MsgTypeName(h.type) +
                                     "' from rank " + std::to_string(h.src) + " came to a rank that is no " + what);
        }
    };
    switch (h.type) {
        case kMsgWorkRequest: need(host_, "host"); host_->OnWorkRequest(m); break;
        case kMsgWork:
            need(pu_ || cachedPu_, "PU");
            if (cachedPu_) cachedPu_->OnWork(m); else pu_->OnWork(m);
            break;
        case kMsgListRequest:
        case kMsgBoxRequest: need(au_, "AU"); au_->OnRequests(std::move(m)); break;
        case kMsgBoxReply: need(pu_, "PU"); pu_->OnBoxReply(m); break;
        case kMsgControllerRequest:
            need(layout_.controller == router_.Rank(), "object controller");
            // The controller looks up the AU (the PU named it from the same table) and passes
            // the requests on, naming the PU that asked.
            router_.Send(int(h.aux), kMsgListRequest, uint32_t(h.src), h.count,
                         m.data() + sizeof(MsgHeader), h.count * sizeof(ListRequest));
            ++forwardedForController_;
            break;
        case kMsgListReply: need(pu_, "PU"); pu_->OnReply(m); break;
        case kMsgTestJob: need(pu_, "PU"); pu_->OnTestJob(m); break;
        case kMsgTestResult: need(pu_, "PU"); pu_->OnTestResult(m); break;
        case kMsgResults: need(host_, "host"); host_->OnResults(m); break;
        case kMsgBandResults: need(host_, "host"); host_->OnBandResults(m); break;
        case kMsgStop: stopped_ = true; break;
        default:
            throw std::runtime_error("a message of unknown type " + std::to_string(h.type) +
                                     " from rank " + std::to_string(h.src));
    }
}

void Node::Poll() {
    std::vector<char> m;
    while (router_.Receive(m)) Dispatch(std::move(m));
}

bool Node::Step() {
    bool did = false;
    std::vector<char> m;
    while (router_.Receive(m)) {
        Dispatch(std::move(m));
        did = true;
    }
    if (stopped_) return did;
    if (au_) did |= au_->Serve();
    if (pu_) did |= pu_->Step();
    if (cachedPu_) did |= cachedPu_->Step();
    if (host_) did |= host_->Step();
    return did;
}

std::string Node::WaitingFor() const {
    if (stopped_) return "";
    if (pu_ && pu_->WaitingForLists()) {
        return "object lists from " +
               layout_.DescribeSenders(pu_->AusOwing(), router_.Rank(), router_.GetTopology());
    }
    if (cachedPu_ && cachedPu_->WaitingForWork()) {
        return "bands from " + layout_.DescribeSenders({0}, router_.Rank(), router_.GetTopology());
    }
    if (host_ && !host_->Done()) {
        const std::vector<int> owing = host_->PusOwing();
        if (!owing.empty()) {
            return "results from " +
                   layout_.DescribeSenders(owing, router_.Rank(), router_.GetTopology());
        }
    }
    return "";
}

}  // namespace setmpi
